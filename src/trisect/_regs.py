"""generated from config/registers.toml by tools/gen_registers.py: do not edit.

The control register map (docs/registers.md): ADDR_BITS, DATA_BITS; WORDS, every mapped
32-bit word in address order; REGISTERS, the single registers with their fields; CONFIG,
the configuration registers (word offsets, width, alignment); COUNTERS, the counter bank;
ERROR_CODES; OFFSETS, every word's offset by name."""

ADDR_BITS = 12
DATA_BITS = 32

# (offset, name, access, reset, value mask, doc)
WORDS = (
    (0x000, 'ID', 'RO', 0x54524953, 0xffffffff, 'identifies the unit'),
    (0x004, 'VERSION', 'RO', 0x00000003, 0xffffffff, 'register-map version: MAJOR changes break drivers, MINOR ones add registers'),
    (0x008, 'CTRL', 'RW/W1P', 0x00000000, 0x00000007, 'starts a frame, resets the unit, enables the interrupt'),
    (0x00c, 'STATUS', 'RO/W1C', 0x00000000, 0x00000f07, 'frame state; DONE and ERROR are also cleared by an accepted START'),
    (0x040, 'FRAME_WIDTH', 'RW', 0x00000000, 0x0000ffff, 'pixels per row'),
    (0x044, 'FRAME_HEIGHT', 'RW', 0x00000000, 0x0000ffff, 'rows'),
    (0x048, 'ORIGIN_X', 'RW', 0x00000000, 0xffffffff, 'camera origin x (binary32 bit pattern)'),
    (0x04c, 'ORIGIN_Y', 'RW', 0x00000000, 0xffffffff, 'camera origin y'),
    (0x050, 'ORIGIN_Z', 'RW', 0x00000000, 0xffffffff, 'camera origin z'),
    (0x054, 'DIR00_X', 'RW', 0x00000000, 0xffffffff, 'ray direction through the centre of pixel (0, 0), x'),
    (0x058, 'DIR00_Y', 'RW', 0x00000000, 0xffffffff, 'ray direction through the centre of pixel (0, 0), y'),
    (0x05c, 'DIR00_Z', 'RW', 0x00000000, 0xffffffff, 'ray direction through the centre of pixel (0, 0), z'),
    (0x060, 'DIR_DX_X', 'RW', 0x00000000, 0xffffffff, 'direction step from pixel x to x + 1, x'),
    (0x064, 'DIR_DX_Y', 'RW', 0x00000000, 0xffffffff, 'direction step from pixel x to x + 1, y'),
    (0x068, 'DIR_DX_Z', 'RW', 0x00000000, 0xffffffff, 'direction step from pixel x to x + 1, z'),
    (0x06c, 'DIR_DY_X', 'RW', 0x00000000, 0xffffffff, 'direction step from row y to y + 1, x'),
    (0x070, 'DIR_DY_Y', 'RW', 0x00000000, 0xffffffff, 'direction step from row y to y + 1, y'),
    (0x074, 'DIR_DY_Z', 'RW', 0x00000000, 0xffffffff, 'direction step from row y to y + 1, z'),
    (0x078, 'NODE_BASE_LO', 'RW', 0x00000000, 0xffffffff, 'byte address of the BVH node array (node 0 is the root) (bits 31:0)'),
    (0x07c, 'NODE_BASE_HI', 'RW', 0x00000000, 0xffffffff, 'byte address of the BVH node array (node 0 is the root) (bits 63:32)'),
    (0x080, 'TRI_INDEX_BASE_LO', 'RW', 0x00000000, 0xffffffff, 'byte address of the triangle-index array (3 x uint32 per triangle, BVH order) (bits 31:0)'),
    (0x084, 'TRI_INDEX_BASE_HI', 'RW', 0x00000000, 0xffffffff, 'byte address of the triangle-index array (3 x uint32 per triangle, BVH order) (bits 63:32)'),
    (0x088, 'VERTEX_BASE_LO', 'RW', 0x00000000, 0xffffffff, 'byte address of the vertex array (3 x binary32 per vertex) (bits 31:0)'),
    (0x08c, 'VERTEX_BASE_HI', 'RW', 0x00000000, 0xffffffff, 'byte address of the vertex array (3 x binary32 per vertex) (bits 63:32)'),
    (0x090, 'RESULT_BASE_LO', 'RW', 0x00000000, 0xffffffff, 'byte address of the result buffer (one 16-byte record per pixel, row-major) (bits 31:0)'),
    (0x094, 'RESULT_BASE_HI', 'RW', 0x00000000, 0xffffffff, 'byte address of the result buffer (one 16-byte record per pixel, row-major) (bits 63:32)'),
    (0x098, 'SCENE_NODES', 'RW', 0x00000000, 0xffffffff, "nodes in the node array (bounds the unit's node fetches)"),
    (0x09c, 'SCENE_TRIANGLES', 'RW', 0x00000000, 0xffffffff, 'triangles in the triangle-index array'),
    (0x0a0, 'STACK_BASE_LO', 'RW', 0x00000000, 0xffffffff, 'byte address of the traversal-stack spill area (threads x stack depth x entry bytes); aligned to the refill burst (4 KiB always is), checked by the unit at start (bits 31:0)'),
    (0x0a4, 'STACK_BASE_HI', 'RW', 0x00000000, 0xffffffff, 'byte address of the traversal-stack spill area (threads x stack depth x entry bytes); aligned to the refill burst (4 KiB always is), checked by the unit at start (bits 63:32)'),
    (0x0a8, 'SCENE_VERTICES', 'RW', 0x00000000, 0xffffffff, 'vertices in the vertex array (bounds the vertex indices the unit follows)'),
    (0x0ac, 'SCENE_BOUND', 'RW', 0x00000000, 0xffffffff, "largest |coordinate| of the scene's bounding box (binary32; +inf or NaN: no culling); frustum culling is sound only if no vertex lies beyond it; 0 (reset): the unit never culls"),
    (0x100, 'CYCLES_LO', 'RO', 0x00000000, 0xffffffff, 'clock cycles since the last START (busy and idle) (low half; latches HI)'),
    (0x104, 'CYCLES_HI', 'RO', 0x00000000, 0xffffffff, 'clock cycles since the last START (busy and idle) (high half, as latched)'),
    (0x108, 'BUSY_CYCLES_LO', 'RO', 0x00000000, 0xffffffff, "cycles with STATUS.BUSY set: the frame's cycles (low half; latches HI)"),
    (0x10c, 'BUSY_CYCLES_HI', 'RO', 0x00000000, 0xffffffff, "cycles with STATUS.BUSY set: the frame's cycles (high half, as latched)"),
    (0x110, 'NODE_CACHE_HITS_LO', 'RO', 0x00000000, 0xffffffff, 'node cache hits (low half; latches HI)'),
    (0x114, 'NODE_CACHE_HITS_HI', 'RO', 0x00000000, 0xffffffff, 'node cache hits (high half, as latched)'),
    (0x118, 'NODE_CACHE_MISSES_LO', 'RO', 0x00000000, 0xffffffff, 'node cache misses (low half; latches HI)'),
    (0x11c, 'NODE_CACHE_MISSES_HI', 'RO', 0x00000000, 0xffffffff, 'node cache misses (high half, as latched)'),
    (0x120, 'NODE_CACHE_BANK_CONFLICTS_LO', 'RO', 0x00000000, 0xffffffff, 'node cache bank conflicts (low half; latches HI)'),
    (0x124, 'NODE_CACHE_BANK_CONFLICTS_HI', 'RO', 0x00000000, 0xffffffff, 'node cache bank conflicts (high half, as latched)'),
    (0x128, 'INDEX_CACHE_HITS_LO', 'RO', 0x00000000, 0xffffffff, 'triangle-index cache hits (low half; latches HI)'),
    (0x12c, 'INDEX_CACHE_HITS_HI', 'RO', 0x00000000, 0xffffffff, 'triangle-index cache hits (high half, as latched)'),
    (0x130, 'INDEX_CACHE_MISSES_LO', 'RO', 0x00000000, 0xffffffff, 'triangle-index cache misses (low half; latches HI)'),
    (0x134, 'INDEX_CACHE_MISSES_HI', 'RO', 0x00000000, 0xffffffff, 'triangle-index cache misses (high half, as latched)'),
    (0x138, 'INDEX_CACHE_BANK_CONFLICTS_LO', 'RO', 0x00000000, 0xffffffff, 'triangle-index cache bank conflicts (low half; latches HI)'),
    (0x13c, 'INDEX_CACHE_BANK_CONFLICTS_HI', 'RO', 0x00000000, 0xffffffff, 'triangle-index cache bank conflicts (high half, as latched)'),
    (0x140, 'VERTEX_CACHE_HITS_LO', 'RO', 0x00000000, 0xffffffff, 'vertex cache hits (low half; latches HI)'),
    (0x144, 'VERTEX_CACHE_HITS_HI', 'RO', 0x00000000, 0xffffffff, 'vertex cache hits (high half, as latched)'),
    (0x148, 'VERTEX_CACHE_MISSES_LO', 'RO', 0x00000000, 0xffffffff, 'vertex cache misses (low half; latches HI)'),
    (0x14c, 'VERTEX_CACHE_MISSES_HI', 'RO', 0x00000000, 0xffffffff, 'vertex cache misses (high half, as latched)'),
    (0x150, 'VERTEX_CACHE_BANK_CONFLICTS_LO', 'RO', 0x00000000, 0xffffffff, 'vertex cache bank conflicts (low half; latches HI)'),
    (0x154, 'VERTEX_CACHE_BANK_CONFLICTS_HI', 'RO', 0x00000000, 0xffffffff, 'vertex cache bank conflicts (high half, as latched)'),
    (0x158, 'DRAM_READ_BYTES_LO', 'RO', 0x00000000, 0xffffffff, 'bytes read by the memory master (low half; latches HI)'),
    (0x15c, 'DRAM_READ_BYTES_HI', 'RO', 0x00000000, 0xffffffff, 'bytes read by the memory master (high half, as latched)'),
    (0x160, 'DRAM_WRITE_BYTES_LO', 'RO', 0x00000000, 0xffffffff, 'bytes written by the memory master (result records and stack spills) (low half; latches HI)'),
    (0x164, 'DRAM_WRITE_BYTES_HI', 'RO', 0x00000000, 0xffffffff, 'bytes written by the memory master (result records and stack spills) (high half, as latched)'),
    (0x168, 'TU_STEPS_LO', 'RO', 0x00000000, 0xffffffff, 'traversal node steps (low half; latches HI)'),
    (0x16c, 'TU_STEPS_HI', 'RO', 0x00000000, 0xffffffff, 'traversal node steps (high half, as latched)'),
    (0x170, 'IU_TESTS_LO', 'RO', 0x00000000, 0xffffffff, 'ray-triangle tests (low half; latches HI)'),
    (0x174, 'IU_TESTS_HI', 'RO', 0x00000000, 0xffffffff, 'ray-triangle tests (high half, as latched)'),
    (0x178, 'IU_CULLS_LO', 'RO', 0x00000000, 0xffffffff, 'frustum culling tests (low half; latches HI)'),
    (0x17c, 'IU_CULLS_HI', 'RO', 0x00000000, 0xffffffff, 'frustum culling tests (high half, as latched)'),
    (0x180, 'RAYS_LO', 'RO', 0x00000000, 0xffffffff, 'rays generated (low half; latches HI)'),
    (0x184, 'RAYS_HI', 'RO', 0x00000000, 0xffffffff, 'rays generated (high half, as latched)'),
    (0x188, 'RESULT_HITS_LO', 'RO', 0x00000000, 0xffffffff, 'rays that hit a triangle (low half; latches HI)'),
    (0x18c, 'RESULT_HITS_HI', 'RO', 0x00000000, 0xffffffff, 'rays that hit a triangle (high half, as latched)'),
)

OFFSETS = {name: offset for offset, name, *_ in WORDS}

REGISTERS = {
    'ID': {'offset': 0x000, 'doc': 'identifies the unit', 'fields': {
        'MAGIC': {'lsb': 0, 'width': 32, 'access': 'ro', 'reset': 0x54524953, 'doc': 'ASCII "TRIS" (0x54 \'T\' in the top byte)'},
    }},
    'VERSION': {'offset': 0x004, 'doc': 'register-map version: MAJOR changes break drivers, MINOR ones add registers', 'fields': {
        'MINOR': {'lsb': 0, 'width': 16, 'access': 'ro', 'reset': 0x3, 'doc': 'minor version'},
        'MAJOR': {'lsb': 16, 'width': 16, 'access': 'ro', 'reset': 0x0, 'doc': 'major version'},
    }},
    'CTRL': {'offset': 0x008, 'doc': 'starts a frame, resets the unit, enables the interrupt', 'fields': {
        'START': {'lsb': 0, 'width': 1, 'access': 'w1p', 'reset': 0x0, 'doc': '1 starts a frame when STATUS.BUSY is 0 (ignored while busy); reads 0'},
        'SOFT_RESET': {'lsb': 1, 'width': 1, 'access': 'w1p', 'reset': 0x0, 'doc': '1 aborts the frame and clears STATUS and the counters; configuration is kept; reads 0'},
        'IRQ_EN': {'lsb': 2, 'width': 1, 'access': 'rw', 'reset': 0x0, 'doc': 'irq_o = IRQ_EN and (STATUS.DONE or STATUS.ERROR)'},
    }},
    'STATUS': {'offset': 0x00c, 'doc': 'frame state; DONE and ERROR are also cleared by an accepted START', 'fields': {
        'BUSY': {'lsb': 0, 'width': 1, 'access': 'ro', 'reset': 0x0, 'doc': "a frame is running: set by an accepted START, cleared by the unit's done or error"},
        'DONE': {'lsb': 1, 'width': 1, 'access': 'w1c', 'reset': 0x0, 'doc': 'the last frame completed'},
        'ERROR': {'lsb': 2, 'width': 1, 'access': 'w1c', 'reset': 0x0, 'doc': 'the last frame (or START) failed; clearing it also clears ERROR_CODE'},
        'ERROR_CODE': {'lsb': 8, 'width': 4, 'access': 'ro', 'reset': 0x0, 'doc': 'why the last frame or START failed, one of the error codes'},
    }},
}

ERROR_CODES = {
    'NONE': {'value': 0, 'check': 'none', 'doc': 'no error'},
    'BAD_FRAME_SIZE': {'value': 1, 'check': 'start', 'doc': 'FRAME_WIDTH or FRAME_HEIGHT is 0'},
    'EMPTY_SCENE': {'value': 2, 'check': 'start', 'doc': 'SCENE_NODES or SCENE_TRIANGLES is 0 (no root node to fetch)'},
    'MISALIGNED_BASE': {'value': 3, 'check': 'start', 'doc': 'a base address is not a multiple of its alignment'},
    'STACK_OVERFLOW': {'value': 4, 'check': 'unit', 'doc': 'the BVH is deeper than the traversal stack'},
    'AXI_ERROR': {'value': 5, 'check': 'unit', 'doc': 'the memory master received SLVERR or DECERR'},
    'SCENE_INDEX': {'value': 6, 'check': 'unit', 'doc': "a node reference, triangle range or vertex index outside SCENE_NODES / SCENE_TRIANGLES / SCENE_VERTICES (or a leaf larger than the unit's maximum leaf size)"},
}

# offsets: (LO, HI) for a 64-bit register
CONFIG = {
    'FRAME_WIDTH': {'offsets': (0x040,), 'width': 16, 'align': 1, 'float': False, 'doc': 'pixels per row'},
    'FRAME_HEIGHT': {'offsets': (0x044,), 'width': 16, 'align': 1, 'float': False, 'doc': 'rows'},
    'ORIGIN_X': {'offsets': (0x048,), 'width': 32, 'align': 1, 'float': True, 'doc': 'camera origin x (binary32 bit pattern)'},
    'ORIGIN_Y': {'offsets': (0x04c,), 'width': 32, 'align': 1, 'float': True, 'doc': 'camera origin y'},
    'ORIGIN_Z': {'offsets': (0x050,), 'width': 32, 'align': 1, 'float': True, 'doc': 'camera origin z'},
    'DIR00_X': {'offsets': (0x054,), 'width': 32, 'align': 1, 'float': True, 'doc': 'ray direction through the centre of pixel (0, 0), x'},
    'DIR00_Y': {'offsets': (0x058,), 'width': 32, 'align': 1, 'float': True, 'doc': 'ray direction through the centre of pixel (0, 0), y'},
    'DIR00_Z': {'offsets': (0x05c,), 'width': 32, 'align': 1, 'float': True, 'doc': 'ray direction through the centre of pixel (0, 0), z'},
    'DIR_DX_X': {'offsets': (0x060,), 'width': 32, 'align': 1, 'float': True, 'doc': 'direction step from pixel x to x + 1, x'},
    'DIR_DX_Y': {'offsets': (0x064,), 'width': 32, 'align': 1, 'float': True, 'doc': 'direction step from pixel x to x + 1, y'},
    'DIR_DX_Z': {'offsets': (0x068,), 'width': 32, 'align': 1, 'float': True, 'doc': 'direction step from pixel x to x + 1, z'},
    'DIR_DY_X': {'offsets': (0x06c,), 'width': 32, 'align': 1, 'float': True, 'doc': 'direction step from row y to y + 1, x'},
    'DIR_DY_Y': {'offsets': (0x070,), 'width': 32, 'align': 1, 'float': True, 'doc': 'direction step from row y to y + 1, y'},
    'DIR_DY_Z': {'offsets': (0x074,), 'width': 32, 'align': 1, 'float': True, 'doc': 'direction step from row y to y + 1, z'},
    'NODE_BASE': {'offsets': (0x078, 0x07c,), 'width': 64, 'align': 64, 'float': False, 'doc': 'byte address of the BVH node array (node 0 is the root)'},
    'TRI_INDEX_BASE': {'offsets': (0x080, 0x084,), 'width': 64, 'align': 4, 'float': False, 'doc': 'byte address of the triangle-index array (3 x uint32 per triangle, BVH order)'},
    'VERTEX_BASE': {'offsets': (0x088, 0x08c,), 'width': 64, 'align': 4, 'float': False, 'doc': 'byte address of the vertex array (3 x binary32 per vertex)'},
    'RESULT_BASE': {'offsets': (0x090, 0x094,), 'width': 64, 'align': 16, 'float': False, 'doc': 'byte address of the result buffer (one 16-byte record per pixel, row-major)'},
    'SCENE_NODES': {'offsets': (0x098,), 'width': 32, 'align': 1, 'float': False, 'doc': "nodes in the node array (bounds the unit's node fetches)"},
    'SCENE_TRIANGLES': {'offsets': (0x09c,), 'width': 32, 'align': 1, 'float': False, 'doc': 'triangles in the triangle-index array'},
    'STACK_BASE': {'offsets': (0x0a0, 0x0a4,), 'width': 64, 'align': 1, 'float': False, 'doc': 'byte address of the traversal-stack spill area (threads x stack depth x entry bytes); aligned to the refill burst (4 KiB always is), checked by the unit at start'},
    'SCENE_VERTICES': {'offsets': (0x0a8,), 'width': 32, 'align': 1, 'float': False, 'doc': 'vertices in the vertex array (bounds the vertex indices the unit follows)'},
    'SCENE_BOUND': {'offsets': (0x0ac,), 'width': 32, 'align': 1, 'float': True, 'doc': "largest |coordinate| of the scene's bounding box (binary32; +inf or NaN: no culling); frustum culling is sound only if no vertex lies beyond it; 0 (reset): the unit never culls"},
}

COUNTER_INC_WIDTH = 8
COUNTERS = {
    'CYCLES': {'offsets': (0x100, 0x104), 'source': 'cycle', 'input': -1, 'stat': None, 'doc': 'clock cycles since the last START (busy and idle)'},
    'BUSY_CYCLES': {'offsets': (0x108, 0x10c), 'source': 'busy', 'input': -1, 'stat': 'cycles', 'doc': "cycles with STATUS.BUSY set: the frame's cycles"},
    'NODE_CACHE_HITS': {'offsets': (0x110, 0x114), 'source': 'input', 'input': 0, 'stat': 'node_cache.hits', 'doc': 'node cache hits'},
    'NODE_CACHE_MISSES': {'offsets': (0x118, 0x11c), 'source': 'input', 'input': 1, 'stat': 'node_cache.misses', 'doc': 'node cache misses'},
    'NODE_CACHE_BANK_CONFLICTS': {'offsets': (0x120, 0x124), 'source': 'input', 'input': 2, 'stat': 'node_cache.bank_conflicts', 'doc': 'node cache bank conflicts'},
    'INDEX_CACHE_HITS': {'offsets': (0x128, 0x12c), 'source': 'input', 'input': 3, 'stat': 'index_cache.hits', 'doc': 'triangle-index cache hits'},
    'INDEX_CACHE_MISSES': {'offsets': (0x130, 0x134), 'source': 'input', 'input': 4, 'stat': 'index_cache.misses', 'doc': 'triangle-index cache misses'},
    'INDEX_CACHE_BANK_CONFLICTS': {'offsets': (0x138, 0x13c), 'source': 'input', 'input': 5, 'stat': 'index_cache.bank_conflicts', 'doc': 'triangle-index cache bank conflicts'},
    'VERTEX_CACHE_HITS': {'offsets': (0x140, 0x144), 'source': 'input', 'input': 6, 'stat': 'vertex_cache.hits', 'doc': 'vertex cache hits'},
    'VERTEX_CACHE_MISSES': {'offsets': (0x148, 0x14c), 'source': 'input', 'input': 7, 'stat': 'vertex_cache.misses', 'doc': 'vertex cache misses'},
    'VERTEX_CACHE_BANK_CONFLICTS': {'offsets': (0x150, 0x154), 'source': 'input', 'input': 8, 'stat': 'vertex_cache.bank_conflicts', 'doc': 'vertex cache bank conflicts'},
    'DRAM_READ_BYTES': {'offsets': (0x158, 0x15c), 'source': 'input', 'input': 9, 'stat': 'dram.read_bytes', 'doc': 'bytes read by the memory master'},
    'DRAM_WRITE_BYTES': {'offsets': (0x160, 0x164), 'source': 'input', 'input': 10, 'stat': 'dram.write_bytes', 'doc': 'bytes written by the memory master (result records and stack spills)'},
    'TU_STEPS': {'offsets': (0x168, 0x16c), 'source': 'input', 'input': 11, 'stat': 'tu.steps', 'doc': 'traversal node steps'},
    'IU_TESTS': {'offsets': (0x170, 0x174), 'source': 'input', 'input': 12, 'stat': 'iu.tests', 'doc': 'ray-triangle tests'},
    'IU_CULLS': {'offsets': (0x178, 0x17c), 'source': 'input', 'input': 13, 'stat': 'iu.culls', 'doc': 'frustum culling tests'},
    'RAYS': {'offsets': (0x180, 0x184), 'source': 'input', 'input': 14, 'stat': 'raygen.rays', 'doc': 'rays generated'},
    'RESULT_HITS': {'offsets': (0x188, 0x18c), 'source': 'input', 'input': 15, 'stat': 'result.hits', 'doc': 'rays that hit a triangle'},
}
