// generated from config/registers.toml by tools/gen_registers.py: do not edit.
//
// The control register map of rtl/trisect_ctrl_regs.sv (docs/registers.md): byte offsets,
// field positions and reset values, the error codes, the configuration block (one word per
// register, 64-bit values as LO then HI) and its packed view cfg_t, and the counter bank.
// Indices (configuration words, counters, counter inputs) are enums, as lowRISC's reggen
// writes them.
package trisect_regs_pkg;

  localparam int unsigned RegAddrBits = 12;
  localparam int unsigned RegDataBits = 32;
  typedef logic [RegAddrBits-1:0] reg_addr_t;
  typedef logic [RegDataBits-1:0] reg_data_t;

  // ID: identifies the unit
  localparam reg_addr_t AddrId = 12'h000;
  localparam reg_data_t IdReset = 32'h54524953;
  localparam int unsigned IdMagicLsb = 0, IdMagicWidth = 32;  // ro: ASCII "TRIS" (0x54 'T' in the top byte)

  // VERSION: register-map version: MAJOR changes break drivers, MINOR ones add registers
  localparam reg_addr_t AddrVersion = 12'h004;
  localparam reg_data_t VersionReset = 32'h00000003;
  localparam int unsigned VersionMinorLsb = 0, VersionMinorWidth = 16;  // ro: minor version
  localparam int unsigned VersionMajorLsb = 16, VersionMajorWidth = 16;  // ro: major version

  // CTRL: starts a frame, resets the unit, enables the interrupt
  localparam reg_addr_t AddrCtrl = 12'h008;
  localparam reg_data_t CtrlReset = 32'h00000000;
  localparam int unsigned CtrlStartLsb = 0, CtrlStartWidth = 1;  // w1p: 1 starts a frame when STATUS.BUSY is 0 (ignored while busy); reads 0
  localparam int unsigned CtrlSoftResetLsb = 1, CtrlSoftResetWidth = 1;  // w1p: 1 aborts the frame and clears STATUS and the counters; configuration is kept; reads 0
  localparam int unsigned CtrlIrqEnLsb = 2, CtrlIrqEnWidth = 1;  // rw: irq_o = IRQ_EN and (STATUS.DONE or STATUS.ERROR)

  // STATUS: frame state; DONE and ERROR are also cleared by an accepted START
  localparam reg_addr_t AddrStatus = 12'h00c;
  localparam reg_data_t StatusReset = 32'h00000000;
  localparam int unsigned StatusBusyLsb = 0, StatusBusyWidth = 1;  // ro: a frame is running: set by an accepted START, cleared by the unit's done or error
  localparam int unsigned StatusDoneLsb = 1, StatusDoneWidth = 1;  // w1c: the last frame completed
  localparam int unsigned StatusErrorLsb = 2, StatusErrorWidth = 1;  // w1c: the last frame (or START) failed; clearing it also clears ERROR_CODE
  localparam int unsigned StatusErrorCodeLsb = 8, StatusErrorCodeWidth = 4;  // ro: why the last frame or START failed, one of the error codes

  typedef enum logic [3:0] {
    ErrNone = 4'd0,  // none: no error
    ErrBadFrameSize = 4'd1,  // start: FRAME_WIDTH or FRAME_HEIGHT is 0
    ErrEmptyScene = 4'd2,  // start: SCENE_NODES or SCENE_TRIANGLES is 0 (no root node to fetch)
    ErrMisalignedBase = 4'd3,  // start: a base address is not a multiple of its alignment
    ErrStackOverflow = 4'd4,  // unit: the BVH is deeper than the traversal stack
    ErrAxiError = 4'd5,  // unit: the memory master received SLVERR or DECERR
    ErrSceneIndex = 4'd6  // unit: a node reference, triangle range or vertex index outside SCENE_NODES / SCENE_TRIANGLES / SCENE_VERTICES (or a leaf larger than the unit's maximum leaf size)
  } error_code_e;

  // Configuration block: word i at CfgBase + 4 i; only the bits of CfgWordMask are stored.
  localparam reg_addr_t CfgBase = 12'h040;
  localparam int unsigned NumCfgWords = 28;
  typedef enum int unsigned {
    CfgWordFrameWidth, CfgWordFrameHeight, CfgWordOriginX, CfgWordOriginY, CfgWordOriginZ,
    CfgWordDir00X, CfgWordDir00Y, CfgWordDir00Z, CfgWordDirDxX, CfgWordDirDxY, CfgWordDirDxZ,
    CfgWordDirDyX, CfgWordDirDyY, CfgWordDirDyZ, CfgWordNodeBaseLo, CfgWordNodeBaseHi,
    CfgWordTriIndexBaseLo, CfgWordTriIndexBaseHi, CfgWordVertexBaseLo, CfgWordVertexBaseHi,
    CfgWordResultBaseLo, CfgWordResultBaseHi, CfgWordSceneNodes, CfgWordSceneTriangles,
    CfgWordStackBaseLo, CfgWordStackBaseHi, CfgWordSceneVertices, CfgWordSceneBound
  } cfg_word_e;
  // word NumCfgWords-1 first (packed array)
  localparam logic [NumCfgWords-1:0][31:0] CfgWordMask = {32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'hffffffff, 32'h0000ffff, 32'h0000ffff};
  localparam int unsigned NodeBaseAlign = 64;  // bytes (config/trisect.toml bvh.node_bytes)
  localparam int unsigned TriIndexBaseAlign = 4;  // bytes
  localparam int unsigned VertexBaseAlign = 4;  // bytes
  localparam int unsigned ResultBaseAlign = 16;  // bytes

  // What the unit reads: every configuration register, first register most significant.
  typedef struct packed {
    logic [15:0] frame_width;  // pixels per row
    logic [15:0] frame_height;  // rows
    logic [31:0] origin_x;  // camera origin x (binary32 bit pattern)
    logic [31:0] origin_y;  // camera origin y
    logic [31:0] origin_z;  // camera origin z
    logic [31:0] dir00_x;  // ray direction through the centre of pixel (0, 0), x
    logic [31:0] dir00_y;  // ray direction through the centre of pixel (0, 0), y
    logic [31:0] dir00_z;  // ray direction through the centre of pixel (0, 0), z
    logic [31:0] dir_dx_x;  // direction step from pixel x to x + 1, x
    logic [31:0] dir_dx_y;  // direction step from pixel x to x + 1, y
    logic [31:0] dir_dx_z;  // direction step from pixel x to x + 1, z
    logic [31:0] dir_dy_x;  // direction step from row y to y + 1, x
    logic [31:0] dir_dy_y;  // direction step from row y to y + 1, y
    logic [31:0] dir_dy_z;  // direction step from row y to y + 1, z
    logic [63:0] node_base;  // byte address of the BVH node array (node 0 is the root)
    logic [63:0] tri_index_base;  // byte address of the triangle-index array (3 x uint32 per triangle, BVH order)
    logic [63:0] vertex_base;  // byte address of the vertex array (3 x binary32 per vertex)
    logic [63:0] result_base;  // byte address of the result buffer (one 16-byte record per pixel, row-major)
    logic [31:0] scene_nodes;  // nodes in the node array (bounds the unit's node fetches)
    logic [31:0] scene_triangles;  // triangles in the triangle-index array
    logic [63:0] stack_base;  // byte address of the traversal-stack spill area (threads x stack depth x entry bytes); aligned to the refill burst (4 KiB always is), checked by the unit at start
    logic [31:0] scene_vertices;  // vertices in the vertex array (bounds the vertex indices the unit follows)
    logic [31:0] scene_bound;  // largest |coordinate| of the scene's bounding box (binary32; +inf or NaN: no culling); frustum culling is sound only if no vertex lies beyond it; 0 (reset): the unit never culls
  } cfg_t;

  function automatic cfg_t cfg_from_words(input logic [NumCfgWords-1:0][31:0] w);
    cfg_t c;
    c.frame_width = w[CfgWordFrameWidth][15:0];
    c.frame_height = w[CfgWordFrameHeight][15:0];
    c.origin_x = w[CfgWordOriginX][31:0];
    c.origin_y = w[CfgWordOriginY][31:0];
    c.origin_z = w[CfgWordOriginZ][31:0];
    c.dir00_x = w[CfgWordDir00X][31:0];
    c.dir00_y = w[CfgWordDir00Y][31:0];
    c.dir00_z = w[CfgWordDir00Z][31:0];
    c.dir_dx_x = w[CfgWordDirDxX][31:0];
    c.dir_dx_y = w[CfgWordDirDxY][31:0];
    c.dir_dx_z = w[CfgWordDirDxZ][31:0];
    c.dir_dy_x = w[CfgWordDirDyX][31:0];
    c.dir_dy_y = w[CfgWordDirDyY][31:0];
    c.dir_dy_z = w[CfgWordDirDyZ][31:0];
    c.node_base = {w[CfgWordNodeBaseHi], w[CfgWordNodeBaseLo]};
    c.tri_index_base = {w[CfgWordTriIndexBaseHi], w[CfgWordTriIndexBaseLo]};
    c.vertex_base = {w[CfgWordVertexBaseHi], w[CfgWordVertexBaseLo]};
    c.result_base = {w[CfgWordResultBaseHi], w[CfgWordResultBaseLo]};
    c.scene_nodes = w[CfgWordSceneNodes][31:0];
    c.scene_triangles = w[CfgWordSceneTriangles][31:0];
    c.stack_base = {w[CfgWordStackBaseHi], w[CfgWordStackBaseLo]};
    c.scene_vertices = w[CfgWordSceneVertices][31:0];
    c.scene_bound = w[CfgWordSceneBound][31:0];
    return c;
  endfunction

  // Counter bank: counter i has its LO word at CntBase + 8 i, its HI word 4 bytes above.
  localparam reg_addr_t CntBase = 12'h100;
  localparam int unsigned NumCounters = 18;
  localparam int unsigned NumCntInputs = 16;  // cnt_inc_i entries
  localparam int unsigned CntIncWidth = 8;
  typedef enum int unsigned {
    CntCycles = 0,  // cycle: clock cycles since the last START (busy and idle)
    CntBusyCycles = 1,  // busy: cycles with STATUS.BUSY set: the frame's cycles
    CntNodeCacheHits = 2,  // input; cnt_inc_i[0]: node cache hits
    CntNodeCacheMisses = 3,  // input; cnt_inc_i[1]: node cache misses
    CntNodeCacheBankConflicts = 4,  // input; cnt_inc_i[2]: node cache bank conflicts
    CntIndexCacheHits = 5,  // input; cnt_inc_i[3]: triangle-index cache hits
    CntIndexCacheMisses = 6,  // input; cnt_inc_i[4]: triangle-index cache misses
    CntIndexCacheBankConflicts = 7,  // input; cnt_inc_i[5]: triangle-index cache bank conflicts
    CntVertexCacheHits = 8,  // input; cnt_inc_i[6]: vertex cache hits
    CntVertexCacheMisses = 9,  // input; cnt_inc_i[7]: vertex cache misses
    CntVertexCacheBankConflicts = 10,  // input; cnt_inc_i[8]: vertex cache bank conflicts
    CntDramReadBytes = 11,  // input; cnt_inc_i[9]: bytes read by the memory master
    CntDramWriteBytes = 12,  // input; cnt_inc_i[10]: bytes written by the memory master (result records and stack spills)
    CntTuSteps = 13,  // input; cnt_inc_i[11]: traversal node steps
    CntIuTests = 14,  // input; cnt_inc_i[12]: ray-triangle tests
    CntIuCulls = 15,  // input; cnt_inc_i[13]: frustum culling tests
    CntRays = 16,  // input; cnt_inc_i[14]: rays generated
    CntResultHits = 17  // input; cnt_inc_i[15]: rays that hit a triangle
  } cnt_e;
  typedef enum int unsigned {
    CntInNodeCacheHits, CntInNodeCacheMisses, CntInNodeCacheBankConflicts, CntInIndexCacheHits,
    CntInIndexCacheMisses, CntInIndexCacheBankConflicts, CntInVertexCacheHits,
    CntInVertexCacheMisses, CntInVertexCacheBankConflicts, CntInDramReadBytes, CntInDramWriteBytes,
    CntInTuSteps, CntInIuTests, CntInIuCulls, CntInRays, CntInResultHits
  } cnt_in_e;

  // Each counter's increment this cycle: 1, STATUS.BUSY, or its cnt_inc_i entry.
  function automatic logic [NumCounters-1:0][CntIncWidth-1:0] cnt_increments(input logic busy, input logic [NumCntInputs-1:0][CntIncWidth-1:0] inc);
    logic [NumCounters-1:0][CntIncWidth-1:0] d;
    d[CntCycles] = CntIncWidth'(1);
    d[CntBusyCycles] = CntIncWidth'(busy);
    d[CntNodeCacheHits] = inc[CntInNodeCacheHits];
    d[CntNodeCacheMisses] = inc[CntInNodeCacheMisses];
    d[CntNodeCacheBankConflicts] = inc[CntInNodeCacheBankConflicts];
    d[CntIndexCacheHits] = inc[CntInIndexCacheHits];
    d[CntIndexCacheMisses] = inc[CntInIndexCacheMisses];
    d[CntIndexCacheBankConflicts] = inc[CntInIndexCacheBankConflicts];
    d[CntVertexCacheHits] = inc[CntInVertexCacheHits];
    d[CntVertexCacheMisses] = inc[CntInVertexCacheMisses];
    d[CntVertexCacheBankConflicts] = inc[CntInVertexCacheBankConflicts];
    d[CntDramReadBytes] = inc[CntInDramReadBytes];
    d[CntDramWriteBytes] = inc[CntInDramWriteBytes];
    d[CntTuSteps] = inc[CntInTuSteps];
    d[CntIuTests] = inc[CntInIuTests];
    d[CntIuCulls] = inc[CntInIuCulls];
    d[CntRays] = inc[CntInRays];
    d[CntResultHits] = inc[CntInResultHits];
    return d;
  endfunction

endpackage
