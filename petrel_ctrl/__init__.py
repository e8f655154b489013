"""petrel-ctrl: control-design and linear-analysis workbench for the PETREL glider."""
