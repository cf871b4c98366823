"""Hardware flows: the RTL file list, Verilator lint, co-simulation and resource counts, synthesis and
gate-level simulation, and the store of their results."""
