"""generated from config/trisect.toml by tools/gen_config.py: do not edit.

CONFIG: every value by table and key (derived values included); DESCRIPTORS: each key's
type, range, unit, parts that read it and doc; the derived-quantity functions; IU_CONFIGS;
the reciprocal table."""

# [cache.node], [cache.index], [cache.vertex] declare the same keys: each key's descriptor once (all but
# default and doc), then each table's defaults and docs.
_CACHE_KEYS = {
    'size_bytes': {'type': 'int', 'min': 16, 'max': 16777216, 'choices': (), 'pow2': True, 'unit': 'bytes', 'used_by': ('unit', 'sim'), 'runtime': True, 'derived': None, 'hardware': None},
    'line_bytes': {'type': 'int', 'min': 4, 'max': 4096, 'choices': (), 'pow2': True, 'unit': 'bytes', 'used_by': ('unit', 'sim'), 'runtime': True, 'derived': None, 'hardware': None},
    'ways': {'type': 'int', 'min': 1, 'max': 1024, 'choices': (), 'pow2': True, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': True, 'derived': None, 'hardware': None},
    'banks': {'type': 'int', 'min': 1, 'max': 64, 'choices': (), 'pow2': True, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': True, 'derived': None, 'hardware': None},
    'replacement': {'type': 'choice', 'min': None, 'max': None, 'choices': ('lru', 'fifo', 'random'), 'pow2': False, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': True, 'derived': None, 'hardware': None},
    'hit_latency': {'type': 'int', 'min': 1, 'max': 64, 'choices': (), 'pow2': False, 'unit': 'cycles', 'used_by': ('unit', 'sim'), 'runtime': True, 'derived': None, 'hardware': None},
    'mshrs': {'type': 'int', 'min': 1, 'max': 256, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': True, 'derived': None, 'hardware': None},
}
_CACHE_TABLES = {
    'node': ({'size_bytes': 4096, 'line_bytes': 64, 'ways': 8, 'banks': 1, 'replacement': 'lru', 'hit_latency': 1, 'mshrs': 1}, {'size_bytes': 'node cache capacity', 'line_bytes': 'node cache line (64: one BVH node)', 'ways': 'node cache associativity', 'banks': 'node cache banks (line-interleaved)', 'replacement': 'node cache replacement policy', 'hit_latency': 'node cache hit latency', 'mshrs': 'node cache outstanding line misses'}),
    'index': ({'size_bytes': 1024, 'line_bytes': 32, 'ways': 4, 'banks': 1, 'replacement': 'lru', 'hit_latency': 1, 'mshrs': 1}, {'size_bytes': 'triangle-index cache capacity', 'line_bytes': 'triangle-index cache line', 'ways': 'triangle-index cache associativity', 'banks': 'triangle-index cache banks (line-interleaved)', 'replacement': 'triangle-index cache replacement policy', 'hit_latency': 'triangle-index cache hit latency', 'mshrs': 'triangle-index cache outstanding line misses'}),
    'vertex': ({'size_bytes': 1024, 'line_bytes': 32, 'ways': 4, 'banks': 2, 'replacement': 'lru', 'hit_latency': 1, 'mshrs': 1}, {'size_bytes': 'vertex cache capacity', 'line_bytes': 'vertex cache line', 'ways': 'vertex cache associativity', 'banks': 'vertex cache banks (line-interleaved)', 'replacement': 'vertex cache replacement policy', 'hit_latency': 'vertex cache hit latency', 'mshrs': 'vertex cache outstanding line misses'}),
}

CONFIG = {
    'fp': {
        'exp_bits': 8,
        'man_bits': 23,
        'canonical_nan': 2143289344,
    },
    'rec': {
        'index_bits': 7,
        'c0_frac_bits': 28,
        'c1_frac_bits': 19,
        'c2_frac_bits': 12,
        'sq_drop_bits': 14,
    },
    'iu': {
        'fold': 2,
        'cull': True,
        'add_stages': 2,
        'mul_stages': 2,
        'rec_stages': 3,
        'cmp_stages': 0,
        'tag_bits': 6,
        'tags': 64,
    },
    'bvh': {
        'max_leaf_size': 6,
        'sah_bins': 16,
        'cost_traversal': 1.0,
        'cost_intersect': 1.0,
        'max_depth': 64,
        'node_bytes': 64,
        'index_bytes': 12,
        'vertex_bytes': 12,
    },
    'traversal': {
        'stack_depth': 64,
        'latency': 9,
    },
    'raygen': {
        'lanes': 1,
    },
    'leaf': {
        'slots': 1,
    },
    'render': {
        'width': 512,
        'height': 384,
        'tile': 8,
    },
    'sim': {
        'threads': 8,
        'packet_width': 2,
        'cull_min_rays': 2,
        'units': 1,
        'traversal_units': 1,
        'leaf_overlap': False,
        'stack_entries': 4,
        'clock_mhz': 100.0,
        'placement_utilization': 0.7,
        'sram_um2_per_bit': 9.63,
        'sram_2p_um2_per_bit': 17.37,
    },
    'storage': {
        'flop_max_bits': 16384,
    },
    'cache': {
        **{t: dict(defaults) for t, (defaults, _) in _CACHE_TABLES.items()},
    },
    'dram': {
        'latency_ns': 60.0,
        'bandwidth_gbps': 6.4,
    },
}

DESCRIPTORS = {
    'fp.exp_bits': {'type': 'int', 'default': 8, 'min': None, 'max': None, 'choices': (8,), 'pow2': False, 'unit': '', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'exponent bits (IEEE binary32)', 'derived': None, 'hardware': None},
    'fp.man_bits': {'type': 'int', 'default': 23, 'min': None, 'max': None, 'choices': (23,), 'pow2': False, 'unit': '', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'significand fraction bits (IEEE binary32)', 'derived': None, 'hardware': None},
    'fp.canonical_nan': {'type': 'int', 'default': 2143289344, 'min': 0, 'max': 4294967295, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'the one NaN every unit returns (bit pattern)', 'derived': None, 'hardware': None},
    'rec.index_bits': {'type': 'int', 'default': 7, 'min': 4, 'max': 10, 'choices': (), 'pow2': False, 'unit': 'bits', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'table index: 2^index_bits segments (128)', 'derived': None, 'hardware': None},
    'rec.c0_frac_bits': {'type': 'int', 'default': 28, 'min': 1, 'max': 31, 'choices': (), 'pow2': False, 'unit': 'bits', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'fraction bits of c0 in (0.5, 1)', 'derived': None, 'hardware': None},
    'rec.c1_frac_bits': {'type': 'int', 'default': 19, 'min': 1, 'max': 31, 'choices': (), 'pow2': False, 'unit': 'bits', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'fraction bits of c1 in (0.25, 1)', 'derived': None, 'hardware': None},
    'rec.c2_frac_bits': {'type': 'int', 'default': 12, 'min': 1, 'max': 31, 'choices': (), 'pow2': False, 'unit': 'bits', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'fraction bits of c2 in (0.125, 1)', 'derived': None, 'hardware': None},
    'rec.sq_drop_bits': {'type': 'int', 'default': 14, 'min': 0, 'max': 31, 'choices': (), 'pow2': False, 'unit': 'bits', 'used_by': ('rtl', 'model'), 'runtime': False, 'doc': 'low bits of dx^2 dropped before the c2 product', 'derived': None, 'hardware': None},
    'iu.fold': {'type': 'int', 'default': 2, 'min': None, 'max': None, 'choices': (1, 2), 'pow2': False, 'unit': '', 'used_by': ('rtl', 'sim'), 'runtime': True, 'doc': '1: 2 cross + 4 dot modules; 2: 1 cross + 2 dot, odd/even phases', 'derived': None, 'hardware': None},
    'iu.cull': {'type': 'bool', 'default': True, 'min': None, 'max': None, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('rtl', 'sim'), 'runtime': True, 'doc': 'frustum culling shares the core multipliers', 'derived': None, 'hardware': None},
    'iu.add_stages': {'type': 'int', 'default': 2, 'min': 0, 'max': 8, 'choices': (), 'pow2': False, 'unit': 'cycles', 'used_by': ('rtl', 'sim'), 'runtime': True, 'doc': 'pipeline registers inside one FP adder/subtractor', 'derived': None, 'hardware': None},
    'iu.mul_stages': {'type': 'int', 'default': 2, 'min': 0, 'max': 8, 'choices': (), 'pow2': False, 'unit': 'cycles', 'used_by': ('rtl', 'sim'), 'runtime': True, 'doc': 'pipeline registers inside one FP multiplier', 'derived': None, 'hardware': None},
    'iu.rec_stages': {'type': 'int', 'default': 3, 'min': 0, 'max': 8, 'choices': (), 'pow2': False, 'unit': 'cycles', 'used_by': ('rtl', 'sim'), 'runtime': True, 'doc': 'pipeline registers inside the reciprocal unit', 'derived': None, 'hardware': None},
    'iu.cmp_stages': {'type': 'int', 'default': 0, 'min': 0, 'max': 8, 'choices': (), 'pow2': False, 'unit': 'cycles', 'used_by': ('rtl', 'sim'), 'runtime': True, 'doc': 'comparator registers (0: combinational, registered by the stage around them)', 'derived': None, 'hardware': None},
    'iu.tag_bits': {'type': 'int', 'default': 6, 'min': 1, 'max': 16, 'choices': (), 'pow2': False, 'unit': 'bits', 'used_by': ('rtl', 'sim'), 'runtime': True, 'doc': 'thread tag width: 2^tag_bits rays in flight (64)', 'derived': None, 'hardware': None},
    'iu.tags': {'type': 'int', 'default': 64, 'min': None, 'max': None, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('rtl', 'sim'), 'runtime': False, 'doc': 'thread tags, 2^tag_bits', 'derived': ('tag_count', ('iu.tag_bits',)), 'hardware': None},
    'bvh.max_leaf_size': {'type': 'int', 'default': 6, 'min': 1, 'max': 15, 'choices': (), 'pow2': False, 'unit': 'triangles', 'used_by': ('unit', 'model', 'sim', 'python'), 'runtime': False, 'doc': 'triangles per leaf (the node format holds up to 15)', 'derived': None, 'hardware': None},
    'bvh.sah_bins': {'type': 'int', 'default': 16, 'min': 2, 'max': 256, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('model', 'python'), 'runtime': False, 'doc': 'SAH bins per axis', 'derived': None, 'hardware': None},
    'bvh.cost_traversal': {'type': 'real', 'default': 1.0, 'min': 0.001, 'max': 1000.0, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('model',), 'runtime': False, 'doc': 'SAH cost of one node step relative to one ray-triangle test', 'derived': None, 'hardware': None},
    'bvh.cost_intersect': {'type': 'real', 'default': 1.0, 'min': 0.001, 'max': 1000.0, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('model',), 'runtime': False, 'doc': 'SAH cost of one ray-triangle test', 'derived': None, 'hardware': None},
    'bvh.max_depth': {'type': 'int', 'default': 64, 'min': 1, 'max': 1024, 'choices': (), 'pow2': False, 'unit': 'levels', 'used_by': ('model', 'sim'), 'runtime': False, 'doc': 'deepest tree; equals the traversal stack depth, so a deeper tree is impossible', 'derived': None, 'hardware': None},
    'bvh.node_bytes': {'type': 'int', 'default': 64, 'min': None, 'max': None, 'choices': (64,), 'pow2': False, 'unit': 'bytes', 'used_by': ('unit', 'model', 'sim'), 'runtime': False, 'doc': 'two child boxes (2 x 24 B) + two child references (2 x 4 B) + 8 B pad', 'derived': None, 'hardware': None},
    'bvh.index_bytes': {'type': 'int', 'default': 12, 'min': None, 'max': None, 'choices': (12,), 'pow2': False, 'unit': 'bytes', 'used_by': ('unit', 'model', 'sim'), 'runtime': False, 'doc': 'one triangle: three uint32 vertex indices', 'derived': None, 'hardware': None},
    'bvh.vertex_bytes': {'type': 'int', 'default': 12, 'min': None, 'max': None, 'choices': (12,), 'pow2': False, 'unit': 'bytes', 'used_by': ('unit', 'model', 'sim'), 'runtime': False, 'doc': 'one vertex: three binary32', 'derived': None, 'hardware': None},
    'traversal.stack_depth': {'type': 'int', 'default': 64, 'min': 1, 'max': 1024, 'choices': (), 'pow2': False, 'unit': 'entries', 'used_by': ('unit', 'model', 'sim'), 'runtime': True, 'doc': "logical depth of each thread's traversal stack (>= bvh.max_depth)", 'derived': None, 'hardware': None},
    'traversal.latency': {'type': 'int', 'default': 9, 'min': None, 'max': None, 'choices': (), 'pow2': False, 'unit': 'cycles', 'used_by': ('rtl', 'sim', 'python'), 'runtime': False, 'doc': 'cycles of one pipelined node step (slab test on both children)', 'derived': ('tu_latency', ('iu.add_stages', 'iu.mul_stages')), 'hardware': None},
    'raygen.lanes': {'type': 'int', 'default': 1, 'min': None, 'max': None, 'choices': (1, 3), 'pow2': False, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': False, 'doc': 'ray generator lanes: 3 = a ray per cycle (6 mul, 6 add, 3 rec), 1 = a component per cycle', 'derived': None, 'hardware': None},
    'leaf.slots': {'type': 'int', 'default': 1, 'min': 1, 'max': 16, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': False, 'doc': 'leaves in flight in the leaf fetch', 'derived': None, 'hardware': None},
    'render.width': {'type': 'int', 'default': 512, 'min': 1, 'max': 16384, 'choices': (), 'pow2': False, 'unit': 'pixels', 'used_by': ('python',), 'runtime': False, 'doc': 'default image width', 'derived': None, 'hardware': None},
    'render.height': {'type': 'int', 'default': 384, 'min': 1, 'max': 16384, 'choices': (), 'pow2': False, 'unit': 'pixels', 'used_by': ('python',), 'runtime': False, 'doc': 'default image height', 'derived': None, 'hardware': None},
    'render.tile': {'type': 'int', 'default': 8, 'min': 1, 'max': 256, 'choices': (), 'pow2': False, 'unit': 'pixels', 'used_by': ('unit', 'model', 'sim'), 'runtime': True, 'doc': 'primary rays are generated in tile x tile blocks', 'derived': None, 'hardware': None},
    'sim.threads': {'type': 'int', 'default': 8, 'min': 1, 'max': 65536, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': True, 'doc': 'ray threads (packets) in flight', 'derived': None, 'hardware': None},
    'sim.packet_width': {'type': 'int', 'default': 2, 'min': 1, 'max': 8, 'choices': (), 'pow2': True, 'unit': '', 'used_by': ('unit', 'sim'), 'runtime': True, 'doc': 'a packet is packet_width x packet_width primary rays (1 = no packets)', 'derived': None, 'hardware': None},
    'sim.cull_min_rays': {'type': 'int', 'default': 2, 'min': 1, 'max': 64, 'choices': (), 'pow2': False, 'unit': 'rays', 'used_by': ('unit', 'sim'), 'runtime': True, 'doc': 'a packet frustum-culls a node only when >= this many rays are active', 'derived': None, 'hardware': None},
    'sim.units': {'type': 'int', 'default': 1, 'min': 1, 'max': 1024, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('sim',), 'runtime': True, 'doc': 'ray tracing units sharing one DRAM bus (each has its own caches)', 'derived': None, 'hardware': 1},
    'sim.traversal_units': {'type': 'int', 'default': 1, 'min': 1, 'max': 8, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('sim',), 'runtime': True, 'doc': 'TU pipelines per ray tracing unit, one node step per cycle each', 'derived': None, 'hardware': 1},
    'sim.leaf_overlap': {'type': 'bool', 'default': False, 'min': None, 'max': None, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('sim',), 'runtime': True, 'doc': "a thread pops on while its leaf's tests are in the IU", 'derived': None, 'hardware': False},
    'sim.stack_entries': {'type': 'int', 'default': 4, 'min': 1, 'max': 1024, 'choices': (), 'pow2': False, 'unit': 'entries', 'used_by': ('unit', 'sim'), 'runtime': True, 'doc': "on-chip entries of each thread's stack (<= traversal.stack_depth)", 'derived': None, 'hardware': None},
    'sim.clock_mhz': {'type': 'real', 'default': 100.0, 'min': 1.0, 'max': 10000.0, 'choices': (), 'pow2': False, 'unit': 'MHz', 'used_by': ('sim',), 'runtime': True, 'doc': 'unit clock used only when no synthesis result gives fmax', 'derived': None, 'hardware': None},
    'sim.placement_utilization': {'type': 'real', 'default': 0.7, 'min': 0.01, 'max': 1.0, 'choices': (), 'pow2': False, 'unit': '', 'used_by': ('sim',), 'runtime': True, 'doc': 'area model: standard-cell area / placement utilization = block area', 'derived': None, 'hardware': None},
    'sim.sram_um2_per_bit': {'type': 'real', 'default': 9.63, 'min': 0.001, 'max': 1000.0, 'choices': (), 'pow2': False, 'unit': 'um^2/bit', 'used_by': ('sim',), 'runtime': True, 'doc': 'area model: single-port SRAM macro area per bit', 'derived': None, 'hardware': None},
    'sim.sram_2p_um2_per_bit': {'type': 'real', 'default': 17.37, 'min': 0.001, 'max': 1000.0, 'choices': (), 'pow2': False, 'unit': 'um^2/bit', 'used_by': ('sim',), 'runtime': True, 'doc': 'area model: two-port SRAM macro area per bit', 'derived': None, 'hardware': None},
    'storage.flop_max_bits': {'type': 'int', 'default': 16384, 'min': 0, 'max': 16777216, 'choices': (), 'pow2': False, 'unit': 'bits', 'used_by': ('unit', 'python'), 'runtime': False, 'doc': 'arrays of at most this many bits are flip-flops, larger ones OpenRAM macros (synthesis)', 'derived': None, 'hardware': None},
    **{f"cache.{t}.{name}": {**d, "default": defaults[name], "doc": docs[name]}
       for t, (defaults, docs) in _CACHE_TABLES.items() for name, d in _CACHE_KEYS.items()},
    'dram.latency_ns': {'type': 'real', 'default': 60.0, 'min': 0.0, 'max': 1000000.0, 'choices': (), 'pow2': False, 'unit': 'ns', 'used_by': ('sim',), 'runtime': True, 'doc': 'request to first byte', 'derived': None, 'hardware': None},
    'dram.bandwidth_gbps': {'type': 'real', 'default': 6.4, 'min': 0.001, 'max': 100000.0, 'choices': (), 'pow2': False, 'unit': 'GB/s', 'used_by': ('sim',), 'runtime': True, 'doc': 'bus cap, 1e9 bytes/s', 'derived': None, 'hardware': None},
}


def iu_pipeline_latency(fold: int, add_stages: int, mul_stages: int, rec_stages: int, cmp_stages: int) -> int:
    """Cycles from the IU accepting a request to its result entering the output FIFO (rtl/trisect_iu.sv); the IU latency to out_valid is this + 1. Culling requests travel the same pipeline with the same latency."""
    t_cross = add_stages
    t_dot = t_cross + mul_stages + add_stages
    t_norm = t_dot + mul_stages + 2 * add_stages
    rec_wait = 1 if fold == 2 and rec_stages == 0 else rec_stages
    t_scale = t_norm + rec_wait
    t_cmp = t_scale + mul_stages + add_stages
    return t_cmp + cmp_stages


def tu_latency(add_stages: int, mul_stages: int) -> int:
    """Cycles of one pipelined traversal node step, the slab test on both children (rtl/trisect_tu_step.sv): subtract, two multiplies, then three compare/select levels."""
    return add_stages + 2 * mul_stages + 3


def tag_count(tag_bits: int) -> int:
    """Thread tags (rays or packets in flight) a tag of tag_bits bits can name."""
    return 1 << tag_bits


def probe_min(cull_min_rays: int, tu_latency: int) -> int:
    """Rays a visit needs before its leader probes alone (trisect_rtu's ProbeMin): at least sim.cull_min_rays and more than the node step's latency, since a probe costs a round trip through the node step that fewer rays would not win back."""
    return cull_min_rays if cull_min_rays > tu_latency else tu_latency + 1


def culling_built(iu_cull: int, probe_rays: int, packet_width: int) -> int:
    """1 if the unit builds frustum culling (trisect_rtu's Culling): iu.cull is set and a packet of packet_width^2 rays can hold a probe's probe_rays (probe_min) rays; else no culling logic exists, the IU's culling datapath included."""
    return 1 if iu_cull != 0 and probe_rays <= packet_width * packet_width else 0


def iu_config_name(fold: int, cull: int) -> str:
    """The one spelling of an IU configuration (RTL parameters Fold, Cull)."""
    return f"iu_fold{int(fold)}_cull{int(cull)}"


# Every IU configuration the RTL supports: name -> RTL parameters.
IU_CONFIGS = {
    "iu_fold1_cull0": {"Fold": 1, "Cull": 0},
    "iu_fold1_cull1": {"Fold": 1, "Cull": 1},
    "iu_fold2_cull0": {"Fold": 2, "Cull": 0},
    "iu_fold2_cull1": {"Fold": 2, "Cull": 1},
}

REC_C0 = (267390960, 265326165, 263293014, 261290786, 259318780, 257376317, 255462739, 253577405, 251719695, 249889006, 248084754, 246306368, 244553298, 242825006, 241120971, 239440685, 237783657, 236149405, 234537463, 232947379, 231378710, 229831026, 228303909, 226796953, 225309760, 223841944, 222393129, 220962948, 219551044, 218157069, 216780684, 215421557, 214079367, 212753798, 211444544, 210151305, 208873789, 207611712, 206364795, 205132766, 203915361, 202712321, 201523392, 200348329, 199186889, 198038838, 196903945, 195781985, 194672739, 193575991, 192491531, 191419155, 190358661, 189309853, 188272539, 187246531, 186231644, 185227700, 184234522, 183251938, 182279779, 181317881, 180366081, 179424221, 178492147, 177569707, 176656753, 175753137, 174858719, 173973359, 173096919, 172229265, 171370266, 170519793, 169677720, 168843923, 168018281, 167200673, 166390985, 165589101, 164794908, 164008298, 163229161, 162457392, 161692886, 160935543, 160185260, 159441941, 158705489, 157975809, 157252807, 156536393, 155826478, 155122972, 154425790, 153734847, 153050060, 152371345, 151698624, 151031817, 150370846, 149715636, 149066110, 148422196, 147783821, 147150914, 146523405, 145901224, 145284306, 144672583, 144065989, 143464461, 142867935, 142276349, 141689643, 141107755, 140530627, 139958201, 139390419, 138827226, 138268565, 137714382, 137164624, 136619238, 136078172, 135541374, 135008795, 134480385)
REC_C1 = (520216, 512213, 504393, 496751, 489281, 481978, 474838, 467855, 461025, 454344, 447806, 441409, 435148, 429019, 423019, 417144, 411390, 405755, 400235, 394826, 389526, 384333, 379242, 374252, 369360, 364563, 359859, 355246, 350721, 346281, 341925, 337651, 333457, 329340, 325299, 321332, 317437, 313613, 309857, 306168, 302545, 298986, 295489, 292053, 288677, 285359, 282097, 278892, 275740, 272642, 269596, 266600, 263655, 260757, 257908, 255104, 252346, 249633, 246963, 244336, 241750, 239206, 236701, 234235, 231808, 229418, 227065, 224748, 222467, 220219, 218006, 215826, 213679, 211563, 209479, 207425, 205401, 203407, 201442, 199505, 197596, 195714, 193859, 192030, 190227, 188449, 186696, 184967, 183263, 181581, 179923, 178287, 176674, 175082, 173512, 171963, 170434, 168926, 167438, 165969, 164520, 163089, 161677, 160283, 158907, 157549, 156208, 154885, 153577, 152287, 151013, 149754, 148511, 147284, 146072, 144874, 143692, 142524, 141370, 140230, 139103, 137990, 136891, 135804, 134731, 133670, 132622, 131586)
REC_C2 = (4048, 3955, 3865, 3778, 3693, 3610, 3530, 3453, 3377, 3304, 3233, 3164, 3097, 3032, 2969, 2907, 2847, 2789, 2732, 2677, 2623, 2571, 2520, 2470, 2422, 2375, 2329, 2285, 2241, 2199, 2157, 2117, 2078, 2039, 2002, 1965, 1930, 1895, 1861, 1828, 1796, 1764, 1733, 1703, 1673, 1645, 1617, 1589, 1562, 1536, 1510, 1485, 1461, 1437, 1413, 1390, 1368, 1346, 1324, 1303, 1282, 1262, 1243, 1223, 1204, 1186, 1167, 1150, 1132, 1115, 1098, 1082, 1066, 1050, 1034, 1019, 1004, 990, 976, 961, 948, 934, 921, 908, 895, 883, 870, 858, 846, 835, 823, 812, 801, 790, 780, 769, 759, 749, 739, 730, 720, 711, 701, 692, 683, 675, 666, 658, 649, 641, 633, 625, 618, 610, 602, 595, 588, 581, 574, 567, 560, 553, 546, 540, 534, 527, 521, 515)
