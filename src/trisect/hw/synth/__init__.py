"""The synthesis flow (docs/synthesis.md): Yosys elaboration and technology mapping, OpenSTA
timing, netlist areas and gate-level equivalence, one idea per module (designs, tools,
process, liberty, library, wrapper, flow, sta, area, gatesim, sweeps, analysis, report,
plots). The command line is trisect.cli.synth; the stored results are trisect.hw.results."""
