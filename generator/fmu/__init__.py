"""The beam as an FMU (FMI 2.0 and 3.0, model exchange and co-simulation): variables.py (what the FMU exposes,
its value references and dependencies), description.py (modelDescription.xml), export.py (render, build, pack);
c/beamfmu_model.h (the model behind both FMI versions) and headers/ (the FMI headers, as FMPy ships them, with
their licence) are package data. docs/fmu.md is the user's guide."""
