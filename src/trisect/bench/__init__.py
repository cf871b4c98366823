"""Benchmarks and long verifications (`trisect bench NAME`): they measure and print ratios
against a reference measured in the same run; they are not part of the test suite.

    fp       the host FP path against the integer reference, the reciprocal's error
    embree   agreement with Embree 4 (embreex) on the six scenes; build and render time ratios
    paper    the simulator on the six scenes: the paper's Tables 1 and 3 side by side, targets
"""
