"""ident: modal parameters from hammer tests with a global rational-fraction polynomial fit."""
