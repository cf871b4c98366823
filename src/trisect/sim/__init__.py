"""The cycle-level simulator's front end (the simulator itself is C++, `trisect._core.simulate`).

    run        one simulated frame: the call into the core, its result as a Frame
    hardware   the unit's clock and block areas from the synthesis results (trisect.hw.results)
    area       the area model of one ray tracing unit (logic + SRAM), docs/simulator.md
    metrics    fps, rates, utilizations, hit rates, bandwidth of a simulated frame
    budget     the estimate of a run's simulated cycles and memory, checked before it starts
    evaluate   one configuration on one scene: clock, budget, run, metrics, area together
    report     the text report of `trisect sim`
    sweep      the design-space sweeps of `trisect sweep` and their tables
    plots      the sweeps' plots
"""
