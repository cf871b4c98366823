// generated from config/registers.toml by tools/gen_registers.py: do not edit.
//
// The control register map (docs/registers.md) for the harness drivers and the unit's
// software: offsets, fields, error codes, the configuration words and the bit positions
// of their values in the slave's cfg_o (trisect_regs_pkg::cfg_t), the counter bank.
#pragma once

#include <cstdint>

namespace trisect::regs {

inline constexpr unsigned kAddrBits = 12;
inline constexpr unsigned kDataBits = 32;

// ID: identifies the unit
inline constexpr std::uint32_t kId = 0x000;
inline constexpr std::uint32_t kIdReset = 0x54524953;
inline constexpr unsigned kIdMagicLsb = 0;  // ro: ASCII "TRIS" (0x54 'T' in the top byte)
inline constexpr std::uint32_t kIdMagicMask = 0xffffffff;

// VERSION: register-map version: MAJOR changes break drivers, MINOR ones add registers
inline constexpr std::uint32_t kVersion = 0x004;
inline constexpr std::uint32_t kVersionReset = 0x00000003;
inline constexpr unsigned kVersionMinorLsb = 0;  // ro: minor version
inline constexpr std::uint32_t kVersionMinorMask = 0x0000ffff;
inline constexpr unsigned kVersionMajorLsb = 16;  // ro: major version
inline constexpr std::uint32_t kVersionMajorMask = 0xffff0000;

// CTRL: starts a frame, resets the unit, enables the interrupt
inline constexpr std::uint32_t kCtrl = 0x008;
inline constexpr std::uint32_t kCtrlReset = 0x00000000;
inline constexpr unsigned kCtrlStartLsb = 0;  // w1p: 1 starts a frame when STATUS.BUSY is 0 (ignored while busy); reads 0
inline constexpr std::uint32_t kCtrlStartMask = 0x00000001;
inline constexpr unsigned kCtrlSoftResetLsb = 1;  // w1p: 1 aborts the frame and clears STATUS and the counters; configuration is kept; reads 0
inline constexpr std::uint32_t kCtrlSoftResetMask = 0x00000002;
inline constexpr unsigned kCtrlIrqEnLsb = 2;  // rw: irq_o = IRQ_EN and (STATUS.DONE or STATUS.ERROR)
inline constexpr std::uint32_t kCtrlIrqEnMask = 0x00000004;

// STATUS: frame state; DONE and ERROR are also cleared by an accepted START
inline constexpr std::uint32_t kStatus = 0x00c;
inline constexpr std::uint32_t kStatusReset = 0x00000000;
inline constexpr unsigned kStatusBusyLsb = 0;  // ro: a frame is running: set by an accepted START, cleared by the unit's done or error
inline constexpr std::uint32_t kStatusBusyMask = 0x00000001;
inline constexpr unsigned kStatusDoneLsb = 1;  // w1c: the last frame completed
inline constexpr std::uint32_t kStatusDoneMask = 0x00000002;
inline constexpr unsigned kStatusErrorLsb = 2;  // w1c: the last frame (or START) failed; clearing it also clears ERROR_CODE
inline constexpr std::uint32_t kStatusErrorMask = 0x00000004;
inline constexpr unsigned kStatusErrorCodeLsb = 8;  // ro: why the last frame or START failed, one of the error codes
inline constexpr std::uint32_t kStatusErrorCodeMask = 0x00000f00;

enum class ErrorCode : std::uint32_t {
  kNone = 0,  // none: no error
  kBadFrameSize = 1,  // start: FRAME_WIDTH or FRAME_HEIGHT is 0
  kEmptyScene = 2,  // start: SCENE_NODES or SCENE_TRIANGLES is 0 (no root node to fetch)
  kMisalignedBase = 3,  // start: a base address is not a multiple of its alignment
  kStackOverflow = 4,  // unit: the BVH is deeper than the traversal stack
  kAxiError = 5,  // unit: the memory master received SLVERR or DECERR
  kSceneIndex = 6,  // unit: a node reference, triangle range or vertex index outside SCENE_NODES / SCENE_TRIANGLES / SCENE_VERTICES (or a leaf larger than the unit's maximum leaf size)
};
inline constexpr unsigned kNumErrorCodes = 7;

// The configuration block: word i at kCfgBase + 4 i, value bits `mask`, reset 0.
struct CfgWord {
  const char* name;
  std::uint32_t offset, mask;
};
inline constexpr std::uint32_t kCfgBase = 0x040;
inline constexpr unsigned kNumCfgWords = 28;
inline constexpr CfgWord kCfgWords[kNumCfgWords] = {
    {"FRAME_WIDTH", 0x040, 0x0000ffff},
    {"FRAME_HEIGHT", 0x044, 0x0000ffff},
    {"ORIGIN_X", 0x048, 0xffffffff},
    {"ORIGIN_Y", 0x04c, 0xffffffff},
    {"ORIGIN_Z", 0x050, 0xffffffff},
    {"DIR00_X", 0x054, 0xffffffff},
    {"DIR00_Y", 0x058, 0xffffffff},
    {"DIR00_Z", 0x05c, 0xffffffff},
    {"DIR_DX_X", 0x060, 0xffffffff},
    {"DIR_DX_Y", 0x064, 0xffffffff},
    {"DIR_DX_Z", 0x068, 0xffffffff},
    {"DIR_DY_X", 0x06c, 0xffffffff},
    {"DIR_DY_Y", 0x070, 0xffffffff},
    {"DIR_DY_Z", 0x074, 0xffffffff},
    {"NODE_BASE_LO", 0x078, 0xffffffff},
    {"NODE_BASE_HI", 0x07c, 0xffffffff},
    {"TRI_INDEX_BASE_LO", 0x080, 0xffffffff},
    {"TRI_INDEX_BASE_HI", 0x084, 0xffffffff},
    {"VERTEX_BASE_LO", 0x088, 0xffffffff},
    {"VERTEX_BASE_HI", 0x08c, 0xffffffff},
    {"RESULT_BASE_LO", 0x090, 0xffffffff},
    {"RESULT_BASE_HI", 0x094, 0xffffffff},
    {"SCENE_NODES", 0x098, 0xffffffff},
    {"SCENE_TRIANGLES", 0x09c, 0xffffffff},
    {"STACK_BASE_LO", 0x0a0, 0xffffffff},
    {"STACK_BASE_HI", 0x0a4, 0xffffffff},
    {"SCENE_VERTICES", 0x0a8, 0xffffffff},
    {"SCENE_BOUND", 0x0ac, 0xffffffff},
};
inline constexpr unsigned kCfgWordFrameWidth = 0;
inline constexpr unsigned kCfgWordFrameHeight = 1;
inline constexpr unsigned kCfgWordOriginX = 2;
inline constexpr unsigned kCfgWordOriginY = 3;
inline constexpr unsigned kCfgWordOriginZ = 4;
inline constexpr unsigned kCfgWordDir00X = 5;
inline constexpr unsigned kCfgWordDir00Y = 6;
inline constexpr unsigned kCfgWordDir00Z = 7;
inline constexpr unsigned kCfgWordDirDxX = 8;
inline constexpr unsigned kCfgWordDirDxY = 9;
inline constexpr unsigned kCfgWordDirDxZ = 10;
inline constexpr unsigned kCfgWordDirDyX = 11;
inline constexpr unsigned kCfgWordDirDyY = 12;
inline constexpr unsigned kCfgWordDirDyZ = 13;
inline constexpr unsigned kCfgWordNodeBaseLo = 14;
inline constexpr unsigned kCfgWordNodeBaseHi = 15;
inline constexpr unsigned kCfgWordTriIndexBaseLo = 16;
inline constexpr unsigned kCfgWordTriIndexBaseHi = 17;
inline constexpr unsigned kCfgWordVertexBaseLo = 18;
inline constexpr unsigned kCfgWordVertexBaseHi = 19;
inline constexpr unsigned kCfgWordResultBaseLo = 20;
inline constexpr unsigned kCfgWordResultBaseHi = 21;
inline constexpr unsigned kCfgWordSceneNodes = 22;
inline constexpr unsigned kCfgWordSceneTriangles = 23;
inline constexpr unsigned kCfgWordStackBaseLo = 24;
inline constexpr unsigned kCfgWordStackBaseHi = 25;
inline constexpr unsigned kCfgWordSceneVertices = 26;
inline constexpr unsigned kCfgWordSceneBound = 27;

// A configuration register as the unit sees it in cfg_o: bits [lsb, lsb + width), from
// word `word` (and word + 1 for a 64-bit value); `align` bytes (1: any value).
struct CfgField {
  const char* name;
  unsigned lsb, width, word, align;
  bool is_float;
};
inline constexpr unsigned kCfgBits = 864;
inline constexpr unsigned kNumCfgFields = 23;
inline constexpr CfgField kCfgFields[kNumCfgFields] = {
    {"FRAME_WIDTH", 848, 16, 0, 1, false},
    {"FRAME_HEIGHT", 832, 16, 1, 1, false},
    {"ORIGIN_X", 800, 32, 2, 1, true},
    {"ORIGIN_Y", 768, 32, 3, 1, true},
    {"ORIGIN_Z", 736, 32, 4, 1, true},
    {"DIR00_X", 704, 32, 5, 1, true},
    {"DIR00_Y", 672, 32, 6, 1, true},
    {"DIR00_Z", 640, 32, 7, 1, true},
    {"DIR_DX_X", 608, 32, 8, 1, true},
    {"DIR_DX_Y", 576, 32, 9, 1, true},
    {"DIR_DX_Z", 544, 32, 10, 1, true},
    {"DIR_DY_X", 512, 32, 11, 1, true},
    {"DIR_DY_Y", 480, 32, 12, 1, true},
    {"DIR_DY_Z", 448, 32, 13, 1, true},
    {"NODE_BASE", 384, 64, 14, 64, false},
    {"TRI_INDEX_BASE", 320, 64, 16, 4, false},
    {"VERTEX_BASE", 256, 64, 18, 4, false},
    {"RESULT_BASE", 192, 64, 20, 16, false},
    {"SCENE_NODES", 160, 32, 22, 1, false},
    {"SCENE_TRIANGLES", 128, 32, 23, 1, false},
    {"STACK_BASE", 64, 64, 24, 1, false},
    {"SCENE_VERTICES", 32, 32, 26, 1, false},
    {"SCENE_BOUND", 0, 32, 27, 1, true},
};
inline constexpr unsigned kFieldFrameWidth = 0;
inline constexpr unsigned kFieldFrameHeight = 1;
inline constexpr unsigned kFieldOriginX = 2;
inline constexpr unsigned kFieldOriginY = 3;
inline constexpr unsigned kFieldOriginZ = 4;
inline constexpr unsigned kFieldDir00X = 5;
inline constexpr unsigned kFieldDir00Y = 6;
inline constexpr unsigned kFieldDir00Z = 7;
inline constexpr unsigned kFieldDirDxX = 8;
inline constexpr unsigned kFieldDirDxY = 9;
inline constexpr unsigned kFieldDirDxZ = 10;
inline constexpr unsigned kFieldDirDyX = 11;
inline constexpr unsigned kFieldDirDyY = 12;
inline constexpr unsigned kFieldDirDyZ = 13;
inline constexpr unsigned kFieldNodeBase = 14;
inline constexpr unsigned kFieldTriIndexBase = 15;
inline constexpr unsigned kFieldVertexBase = 16;
inline constexpr unsigned kFieldResultBase = 17;
inline constexpr unsigned kFieldSceneNodes = 18;
inline constexpr unsigned kFieldSceneTriangles = 19;
inline constexpr unsigned kFieldStackBase = 20;
inline constexpr unsigned kFieldSceneVertices = 21;
inline constexpr unsigned kFieldSceneBound = 22;

enum class CntSource { kCycle, kBusy, kInput };
// Counter i: LO word at kCntBase + 8 i, HI word 4 bytes above; `input` indexes cnt_inc_i
// (-1: counted inside the slave); `stat`: the simulator's statistics key ("": none).
struct Counter {
  const char* name;
  const char* stat;
  CntSource source;
  int input;
};
inline constexpr std::uint32_t kCntBase = 0x100;
inline constexpr unsigned kNumCounters = 18;
inline constexpr unsigned kNumCntInputs = 16;
inline constexpr unsigned kCntIncWidth = 8;
inline constexpr Counter kCounters[kNumCounters] = {
    {"CYCLES", "", CntSource::kCycle, -1},
    {"BUSY_CYCLES", "cycles", CntSource::kBusy, -1},
    {"NODE_CACHE_HITS", "node_cache.hits", CntSource::kInput, 0},
    {"NODE_CACHE_MISSES", "node_cache.misses", CntSource::kInput, 1},
    {"NODE_CACHE_BANK_CONFLICTS", "node_cache.bank_conflicts", CntSource::kInput, 2},
    {"INDEX_CACHE_HITS", "index_cache.hits", CntSource::kInput, 3},
    {"INDEX_CACHE_MISSES", "index_cache.misses", CntSource::kInput, 4},
    {"INDEX_CACHE_BANK_CONFLICTS", "index_cache.bank_conflicts", CntSource::kInput, 5},
    {"VERTEX_CACHE_HITS", "vertex_cache.hits", CntSource::kInput, 6},
    {"VERTEX_CACHE_MISSES", "vertex_cache.misses", CntSource::kInput, 7},
    {"VERTEX_CACHE_BANK_CONFLICTS", "vertex_cache.bank_conflicts", CntSource::kInput, 8},
    {"DRAM_READ_BYTES", "dram.read_bytes", CntSource::kInput, 9},
    {"DRAM_WRITE_BYTES", "dram.write_bytes", CntSource::kInput, 10},
    {"TU_STEPS", "tu.steps", CntSource::kInput, 11},
    {"IU_TESTS", "iu.tests", CntSource::kInput, 12},
    {"IU_CULLS", "iu.culls", CntSource::kInput, 13},
    {"RAYS", "raygen.rays", CntSource::kInput, 14},
    {"RESULT_HITS", "result.hits", CntSource::kInput, 15},
};

}  // namespace trisect::regs
