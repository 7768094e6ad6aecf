"""recordings: the MCAP profile wristshock-daq/1, its reader, writer, importers and the virtual lab."""
