"""The configured node / index / vertex caches as parameters of rtl/trisect_cache.sv, shared by
the harnesses that build caches (the cache and memory-port harnesses of trisect.hw.blocks, the
leaf fetch of trisect.hw.leaf)."""
from __future__ import annotations

from trisect._config import CONFIG, DESCRIPTORS

# The -G parameters of trisect_cache, by the cache key of config/trisect.toml.
CACHE_PARAMS = {"line_bytes": "LineBytes", "size_bytes": "SizeBytes", "ways": "Ways", "banks": "Banks",
                "hit_latency": "HitLatency", "mshrs": "Mshrs", "replacement": "Replacement"}
# The short names the co-simulation tops give a cache's parameters after its prefix letter
# (N*, I*, V*: verif/mem, verif/leaf).
CACHE_SHORT = {"LineBytes": "Line", "SizeBytes": "Size", "Ways": "Ways", "Banks": "Banks",
               "HitLatency": "Hit", "Mshrs": "Mshrs", "Replacement": "Repl"}


def configured_caches() -> dict[str, dict[str, int]]:
    """{"node" | "index" | "vertex": trisect_cache parameters} of the configured caches (the
    values the harnesses compile in from the generated C++ header); Replacement is the policy's
    index among the key's choices, as cfg::Replacement numbers them."""
    out = {}
    for name, c in CONFIG["cache"].items():
        choices = DESCRIPTORS[f"cache.{name}.replacement"]["choices"]
        out[name] = {param: choices.index(c[key]) if key == "replacement" else int(c[key])
                     for key, param in CACHE_PARAMS.items()}
    return out
