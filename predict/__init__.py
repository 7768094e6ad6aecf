"""predict: the wrist shock predictor (Kawazoe), sweeps over the face and sweet spots."""
