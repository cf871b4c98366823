// generated from config/trisect.toml by tools/gen_config.py: do not edit
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <type_traits>

namespace trisect::cfg {

// ---- types: choice lists, structs of sibling sub-tables ----
enum class Replacement : std::uint32_t { kLru, kFifo, kRandom };
inline constexpr const char* kReplacementNames[] = {"lru", "fifo", "random"};

// [cache.node], [cache.index], [cache.vertex]
struct CacheParams {
  std::uint32_t size_bytes;
  std::uint32_t line_bytes;
  std::uint32_t ways;
  std::uint32_t banks;
  Replacement replacement;
  std::uint32_t hit_latency;
  std::uint32_t mshrs;
};

// ---- values (config/trisect.toml) ----
inline constexpr std::uint32_t kFpExpBits = 8u;  // exponent bits (IEEE binary32)
inline constexpr std::uint32_t kFpManBits = 23u;  // significand fraction bits (IEEE binary32)
inline constexpr std::uint32_t kFpCanonicalNan = 2143289344u;  // the one NaN every unit returns (bit pattern)
inline constexpr std::uint32_t kRecIndexBits = 7u;  // table index: 2^index_bits segments (128)
inline constexpr std::uint32_t kRecC0FracBits = 28u;  // fraction bits of c0 in (0.5, 1)
inline constexpr std::uint32_t kRecC1FracBits = 19u;  // fraction bits of c1 in (0.25, 1)
inline constexpr std::uint32_t kRecC2FracBits = 12u;  // fraction bits of c2 in (0.125, 1)
inline constexpr std::uint32_t kRecSqDropBits = 14u;  // low bits of dx^2 dropped before the c2 product
inline constexpr std::uint32_t kIuFold = 2u;  // 1: 2 cross + 4 dot modules; 2: 1 cross + 2 dot, odd/even phases
inline constexpr bool kIuCull = true;  // frustum culling shares the core multipliers
inline constexpr std::uint32_t kIuAddStages = 2u;  // pipeline registers inside one FP adder/subtractor
inline constexpr std::uint32_t kIuMulStages = 2u;  // pipeline registers inside one FP multiplier
inline constexpr std::uint32_t kIuRecStages = 3u;  // pipeline registers inside the reciprocal unit
inline constexpr std::uint32_t kIuCmpStages = 0u;  // comparator registers (0: combinational, registered by the stage around them)
inline constexpr std::uint32_t kIuTagBits = 6u;  // thread tag width: 2^tag_bits rays in flight (64)
inline constexpr std::uint32_t kBvhMaxLeafSize = 6u;  // triangles per leaf (the node format holds up to 15)
inline constexpr std::uint32_t kBvhSahBins = 16u;  // SAH bins per axis
inline constexpr double kBvhCostTraversal = 1.0;  // SAH cost of one node step relative to one ray-triangle test
inline constexpr double kBvhCostIntersect = 1.0;  // SAH cost of one ray-triangle test
inline constexpr std::uint32_t kBvhMaxDepth = 64u;  // deepest tree; equals the traversal stack depth, so a deeper tree is impossible
inline constexpr std::uint32_t kBvhNodeBytes = 64u;  // two child boxes (2 x 24 B) + two child references (2 x 4 B) + 8 B pad
inline constexpr std::uint32_t kBvhIndexBytes = 12u;  // one triangle: three uint32 vertex indices
inline constexpr std::uint32_t kBvhVertexBytes = 12u;  // one vertex: three binary32
inline constexpr std::uint32_t kTraversalStackDepth = 64u;  // logical depth of each thread's traversal stack (>= bvh.max_depth)
inline constexpr std::uint32_t kRaygenLanes = 1u;  // ray generator lanes: 3 = a ray per cycle (6 mul, 6 add, 3 rec), 1 = a component per cycle
inline constexpr std::uint32_t kLeafSlots = 1u;  // leaves in flight in the leaf fetch
inline constexpr std::uint32_t kRenderWidth = 512u;  // default image width
inline constexpr std::uint32_t kRenderHeight = 384u;  // default image height
inline constexpr std::uint32_t kRenderTile = 8u;  // primary rays are generated in tile x tile blocks
inline constexpr std::uint32_t kSimThreads = 8u;  // ray threads (packets) in flight
inline constexpr std::uint32_t kSimPacketWidth = 2u;  // a packet is packet_width x packet_width primary rays (1 = no packets)
inline constexpr std::uint32_t kSimCullMinRays = 2u;  // a packet frustum-culls a node only when >= this many rays are active
inline constexpr std::uint32_t kSimUnits = 1u;  // ray tracing units sharing one DRAM bus (each has its own caches)
inline constexpr std::uint32_t kSimTraversalUnits = 1u;  // TU pipelines per ray tracing unit, one node step per cycle each
inline constexpr bool kSimLeafOverlap = false;  // a thread pops on while its leaf's tests are in the IU
inline constexpr std::uint32_t kSimStackEntries = 4u;  // on-chip entries of each thread's stack (<= traversal.stack_depth)
inline constexpr double kSimClockMhz = 100.0;  // unit clock used only when no synthesis result gives fmax
inline constexpr double kSimPlacementUtilization = 0.7;  // area model: standard-cell area / placement utilization = block area
inline constexpr double kSimSramUm2PerBit = 9.63;  // area model: single-port SRAM macro area per bit
inline constexpr double kSimSram2pUm2PerBit = 17.37;  // area model: two-port SRAM macro area per bit
inline constexpr std::uint32_t kStorageFlopMaxBits = 16384u;  // arrays of at most this many bits are flip-flops, larger ones OpenRAM macros (synthesis)
inline constexpr double kDramLatencyNs = 60.0;  // request to first byte
inline constexpr double kDramBandwidthGbps = 6.4;  // bus cap, 1e9 bytes/s
inline constexpr CacheParams kCacheNode = {.size_bytes = 4096u, .line_bytes = 64u, .ways = 8u, .banks = 1u, .replacement = Replacement::kLru, .hit_latency = 1u, .mshrs = 1u};
inline constexpr CacheParams kCacheIndex = {.size_bytes = 1024u, .line_bytes = 32u, .ways = 4u, .banks = 1u, .replacement = Replacement::kLru, .hit_latency = 1u, .mshrs = 1u};
inline constexpr CacheParams kCacheVertex = {.size_bytes = 1024u, .line_bytes = 32u, .ways = 4u, .banks = 2u, .replacement = Replacement::kLru, .hit_latency = 1u, .mshrs = 1u};

// ---- derived quantities (tools/gen_config.py DERIVED) ----
// Cycles from the IU accepting a request to its result entering the output FIFO (rtl/trisect_iu.sv); the IU latency to out_valid is this + 1. Culling requests travel the same pipeline with the same latency.
constexpr std::uint32_t iu_pipeline_latency(std::uint32_t fold, std::uint32_t add_stages, std::uint32_t mul_stages, std::uint32_t rec_stages, std::uint32_t cmp_stages) {
  const std::uint32_t t_cross = add_stages;
  const std::uint32_t t_dot = ((t_cross + mul_stages) + add_stages);
  const std::uint32_t t_norm = ((t_dot + mul_stages) + (2u * add_stages));
  const std::uint32_t rec_wait = (((fold == 2u) && (rec_stages == 0u)) ? 1u : rec_stages);
  const std::uint32_t t_scale = (t_norm + rec_wait);
  const std::uint32_t t_cmp = ((t_scale + mul_stages) + add_stages);
  return (t_cmp + cmp_stages);
}

// Cycles of one pipelined traversal node step, the slab test on both children (rtl/trisect_tu_step.sv): subtract, two multiplies, then three compare/select levels.
constexpr std::uint32_t tu_latency(std::uint32_t add_stages, std::uint32_t mul_stages) {
  return ((add_stages + (2u * mul_stages)) + 3u);
}

// Thread tags (rays or packets in flight) a tag of tag_bits bits can name.
constexpr std::uint32_t tag_count(std::uint32_t tag_bits) {
  return (1u << tag_bits);
}

inline constexpr std::uint32_t kIuTags = tag_count(kIuTagBits);  // thread tags, 2^tag_bits
inline constexpr std::uint32_t kTraversalLatency = tu_latency(kIuAddStages, kIuMulStages);  // cycles of one pipelined node step (slab test on both children)

// Reciprocal table: c0, c1, c2 of each segment, fractions of rec.c0/c1/c2_frac_bits bits.
struct RecCoeffs {
  std::uint32_t c0, c1, c2;
};
inline constexpr RecCoeffs kRecTable[128] = {
    {0x0ff00ff0u, 0x0007f018u, 0x00000fd0u},
    {0x0fd08e55u, 0x0007d0d5u, 0x00000f73u},
    {0x0fb18856u, 0x0007b249u, 0x00000f19u},
    {0x0f92fb22u, 0x0007946fu, 0x00000ec2u},
    {0x0f74e3fcu, 0x00077741u, 0x00000e6du},
    {0x0f57403du, 0x00075abau, 0x00000e1au},
    {0x0f3a0d53u, 0x00073ed6u, 0x00000dcau},
    {0x0f1d48bdu, 0x0007238fu, 0x00000d7du},
    {0x0f00f00fu, 0x000708e1u, 0x00000d31u},
    {0x0ee500eeu, 0x0006eec8u, 0x00000ce8u},
    {0x0ec97912u, 0x0006d53eu, 0x00000ca1u},
    {0x0eae5640u, 0x0006bc41u, 0x00000c5cu},
    {0x0e939652u, 0x0006a3ccu, 0x00000c19u},
    {0x0e79372eu, 0x00068bdbu, 0x00000bd8u},
    {0x0e5f36cbu, 0x0006746bu, 0x00000b99u},
    {0x0e45932du, 0x00065d78u, 0x00000b5bu},
    {0x0e2c4a69u, 0x000646feu, 0x00000b1fu},
    {0x0e135a9du, 0x000630fbu, 0x00000ae5u},
    {0x0dfac1f7u, 0x00061b6bu, 0x00000aacu},
    {0x0de27eb3u, 0x0006064au, 0x00000a75u},
    {0x0dca8f16u, 0x0005f196u, 0x00000a3fu},
    {0x0db2f172u, 0x0005dd4du, 0x00000a0bu},
    {0x0d9ba425u, 0x0005c96au, 0x000009d8u},
    {0x0d84a599u, 0x0005b5ecu, 0x000009a6u},
    {0x0d6df440u, 0x0005a2d0u, 0x00000976u},
    {0x0d578e98u, 0x00059013u, 0x00000947u},
    {0x0d417329u, 0x00057db3u, 0x00000919u},
    {0x0d2ba084u, 0x00056baeu, 0x000008edu},
    {0x0d161544u, 0x00055a01u, 0x000008c1u},
    {0x0d00d00du, 0x000548a9u, 0x00000897u},
    {0x0cebcf8cu, 0x000537a5u, 0x0000086du},
    {0x0cd71275u, 0x000526f3u, 0x00000845u},
    {0x0cc29787u, 0x00051691u, 0x0000081eu},
    {0x0cae5d86u, 0x0005067cu, 0x000007f7u},
    {0x0c9a6340u, 0x0004f6b3u, 0x000007d2u},
    {0x0c86a789u, 0x0004e734u, 0x000007adu},
    {0x0c73293du, 0x0004d7fdu, 0x0000078au},
    {0x0c5fe740u, 0x0004c90du, 0x00000767u},
    {0x0c4ce07bu, 0x0004ba61u, 0x00000745u},
    {0x0c3a13deu, 0x0004abf8u, 0x00000724u},
    {0x0c278061u, 0x00049dd1u, 0x00000704u},
    {0x0c152501u, 0x00048feau, 0x000006e4u},
    {0x0c0300c0u, 0x00048241u, 0x000006c5u},
    {0x0bf112a9u, 0x000474d5u, 0x000006a7u},
    {0x0bdf59c9u, 0x000467a5u, 0x00000689u},
    {0x0bcdd536u, 0x00045aafu, 0x0000066du},
    {0x0bbc8409u, 0x00044df1u, 0x00000651u},
    {0x0bab6561u, 0x0004416cu, 0x00000635u},
    {0x0b9a7863u, 0x0004351cu, 0x0000061au},
    {0x0b89bc37u, 0x00042902u, 0x00000600u},
    {0x0b79300bu, 0x00041d1cu, 0x000005e6u},
    {0x0b68d313u, 0x00041168u, 0x000005cdu},
    {0x0b58a485u, 0x000405e7u, 0x000005b5u},
    {0x0b48a39du, 0x0003fa95u, 0x0000059du},
    {0x0b38cf9bu, 0x0003ef74u, 0x00000585u},
    {0x0b2927c3u, 0x0003e480u, 0x0000056eu},
    {0x0b19ab5cu, 0x0003d9bau, 0x00000558u},
    {0x0b0a59b4u, 0x0003cf21u, 0x00000542u},
    {0x0afb321au, 0x0003c4b3u, 0x0000052cu},
    {0x0aec33e2u, 0x0003ba70u, 0x00000517u},
    {0x0add5e63u, 0x0003b056u, 0x00000502u},
    {0x0aceb0f9u, 0x0003a666u, 0x000004eeu},
    {0x0ac02b01u, 0x00039c9du, 0x000004dbu},
    {0x0ab1cbddu, 0x000392fbu, 0x000004c7u},
    {0x0aa392f3u, 0x00038980u, 0x000004b4u},
    {0x0a957fabu, 0x0003802au, 0x000004a2u},
    {0x0a879171u, 0x000376f9u, 0x0000048fu},
    {0x0a79c7b1u, 0x00036decu, 0x0000047eu},
    {0x0a6c21dfu, 0x00036503u, 0x0000046cu},
    {0x0a5e9f6fu, 0x00035c3bu, 0x0000045bu},
    {0x0a513fd7u, 0x00035396u, 0x0000044au},
    {0x0a440291u, 0x00034b12u, 0x0000043au},
    {0x0a36e71au, 0x000342afu, 0x0000042au},
    {0x0a29ecf1u, 0x00033a6bu, 0x0000041au},
    {0x0a1d1398u, 0x00033247u, 0x0000040au},
    {0x0a105a93u, 0x00032a41u, 0x000003fbu},
    {0x0a03c169u, 0x00032259u, 0x000003ecu},
    {0x09f747a1u, 0x00031a8fu, 0x000003deu},
    {0x09eaecc9u, 0x000312e2u, 0x000003d0u},
    {0x09deb06du, 0x00030b51u, 0x000003c1u},
    {0x09d2921cu, 0x000303dcu, 0x000003b4u},
    {0x09c6916au, 0x0002fc82u, 0x000003a6u},
    {0x09baade9u, 0x0002f543u, 0x00000399u},
    {0x09aee730u, 0x0002ee1eu, 0x0000038cu},
    {0x09a33cd6u, 0x0002e713u, 0x0000037fu},
    {0x0997ae77u, 0x0002e021u, 0x00000373u},
    {0x098c3bacu, 0x0002d948u, 0x00000366u},
    {0x0980e415u, 0x0002d287u, 0x0000035au},
    {0x0975a751u, 0x0002cbdfu, 0x0000034eu},
    {0x096a8501u, 0x0002c54du, 0x00000343u},
    {0x095f7cc7u, 0x0002bed3u, 0x00000337u},
    {0x09548e49u, 0x0002b86fu, 0x0000032cu},
    {0x0949b92eu, 0x0002b222u, 0x00000321u},
    {0x093efd1cu, 0x0002abeau, 0x00000316u},
    {0x093459beu, 0x0002a5c8u, 0x0000030cu},
    {0x0929cebfu, 0x00029fbbu, 0x00000301u},
    {0x091f5bccu, 0x000299c2u, 0x000002f7u},
    {0x09150091u, 0x000293deu, 0x000002edu},
    {0x090abcc0u, 0x00028e0eu, 0x000002e3u},
    {0x09009009u, 0x00028851u, 0x000002dau},
    {0x08f67a1eu, 0x000282a8u, 0x000002d0u},
    {0x08ec7ab4u, 0x00027d11u, 0x000002c7u},
    {0x08e2917eu, 0x0002778du, 0x000002bdu},
    {0x08d8be34u, 0x0002721bu, 0x000002b4u},
    {0x08cf008du, 0x00026cbbu, 0x000002abu},
    {0x08c55842u, 0x0002676du, 0x000002a3u},
    {0x08bbc50du, 0x00026230u, 0x0000029au},
    {0x08b246a8u, 0x00025d05u, 0x00000292u},
    {0x08a8dcd2u, 0x000257e9u, 0x00000289u},
    {0x089f8747u, 0x000252dfu, 0x00000281u},
    {0x089645c5u, 0x00024de5u, 0x00000279u},
    {0x088d180du, 0x000248fau, 0x00000271u},
    {0x0883fddfu, 0x0002441fu, 0x0000026au},
    {0x087af6fdu, 0x00023f54u, 0x00000262u},
    {0x0872032bu, 0x00023a98u, 0x0000025au},
    {0x0869222bu, 0x000235eau, 0x00000253u},
    {0x086053c3u, 0x0002314cu, 0x0000024cu},
    {0x085797b9u, 0x00022cbcu, 0x00000245u},
    {0x084eedd3u, 0x0002283au, 0x0000023eu},
    {0x084655dau, 0x000223c6u, 0x00000237u},
    {0x083dcf95u, 0x00021f5fu, 0x00000230u},
    {0x08355aceu, 0x00021b06u, 0x00000229u},
    {0x082cf750u, 0x000216bbu, 0x00000222u},
    {0x0824a4e6u, 0x0002127cu, 0x0000021cu},
    {0x081c635cu, 0x00020e4bu, 0x00000216u},
    {0x0814327eu, 0x00020a26u, 0x0000020fu},
    {0x080c121bu, 0x0002060eu, 0x00000209u},
    {0x08040201u, 0x00020202u, 0x00000203u},
};

// ---- per-run simulator parameters: every `runtime = true` key ----

struct RunParams {
  struct Iu {
    std::uint32_t fold = kIuFold;
    bool cull = kIuCull;
    std::uint32_t add_stages = kIuAddStages;
    std::uint32_t mul_stages = kIuMulStages;
    std::uint32_t rec_stages = kIuRecStages;
    std::uint32_t cmp_stages = kIuCmpStages;
    std::uint32_t tag_bits = kIuTagBits;
  } iu;
  struct Traversal {
    std::uint32_t stack_depth = kTraversalStackDepth;
  } traversal;
  struct Render {
    std::uint32_t tile = kRenderTile;
  } render;
  struct Sim {
    std::uint32_t threads = kSimThreads;
    std::uint32_t packet_width = kSimPacketWidth;
    std::uint32_t cull_min_rays = kSimCullMinRays;
    std::uint32_t units = kSimUnits;
    std::uint32_t traversal_units = kSimTraversalUnits;
    bool leaf_overlap = kSimLeafOverlap;
    std::uint32_t stack_entries = kSimStackEntries;
    double clock_mhz = kSimClockMhz;
    double placement_utilization = kSimPlacementUtilization;
    double sram_um2_per_bit = kSimSramUm2PerBit;
    double sram_2p_um2_per_bit = kSimSram2pUm2PerBit;
  } sim;
  struct Cache {
    CacheParams node = kCacheNode;
    CacheParams index = kCacheIndex;
    CacheParams vertex = kCacheVertex;
  } cache;
  struct Dram {
    double latency_ns = kDramLatencyNs;
    double bandwidth_gbps = kDramBandwidthGbps;
  } dram;
};

enum class KeyType : std::uint8_t { kInt, kReal, kBool, kChoice };
struct KeyValue {
  std::int64_t i = 0;  // kInt, kBool (0/1), kChoice (index into names)
  double r = 0.0;      // kReal
};
struct RunKey {
  const char* name;  // "section.key" as in config/trisect.toml
  KeyType type;
  std::int64_t imin, imax;  // kInt: inclusive range
  double rmin, rmax;        // kReal: inclusive range
  bool pow2;
  std::span<const std::int64_t> values;  // kInt: the allowed values, when a choice list
  std::span<const char* const> names;    // kChoice: the allowed strings
  const char* unit;
  const char* doc;
  void (*set)(RunParams&, KeyValue);
  KeyValue (*get)(const RunParams&);
};

// A stored field <-> KeyValue by the field's type (values are range-checked before set).
template <class T>
constexpr void store_field(T& field, KeyValue v) {
  if constexpr (std::is_same_v<T, double>) field = v.r;
  else if constexpr (std::is_same_v<T, bool>) field = v.i != 0;
  else field = T(v.i);
}
template <class T>
constexpr KeyValue load_field(const T& field) {
  if constexpr (std::is_same_v<T, double>) return {0, field};
  else return {std::int64_t(field), 0.0};
}
// Setter and getter of the RunParams field at a path of member pointers.
template <auto... path>
void set_at(RunParams& p, KeyValue v) { store_field((p .* ... .* path), v); }
template <auto... path>
KeyValue get_at(const RunParams& p) { return load_field((p .* ... .* path)); }

// kRunKeys in file order from its pieces: single keys and the keys of each shared sub-table.
template <std::size_t... n>
constexpr std::array<RunKey, (n + ...)> join(const std::array<RunKey, n>&... parts) {
  std::array<RunKey, (n + ...)> out{};
  std::size_t i = 0;
  const auto put = [&](const auto& part) { for (const RunKey& k : part) out[i++] = k; };
  (put(parts), ...);
  return out;
}

inline constexpr std::int64_t kIuFoldValues[] = {1, 2};

// The keys of one of [cache.node], [cache.index], [cache.vertex], alike but for name and doc (given in field order).
template <CacheParams RunParams::Cache::*table>
constexpr std::array<RunKey, 7> cache_keys(const char* const (&names)[7], const char* const (&docs)[7]) {
  return {{
      {names[0], KeyType::kInt, 16, 16777216, 0.0, 0.0, true, {}, {}, "bytes", docs[0], set_at<&RunParams::cache, table, &CacheParams::size_bytes>, get_at<&RunParams::cache, table, &CacheParams::size_bytes>},
      {names[1], KeyType::kInt, 4, 4096, 0.0, 0.0, true, {}, {}, "bytes", docs[1], set_at<&RunParams::cache, table, &CacheParams::line_bytes>, get_at<&RunParams::cache, table, &CacheParams::line_bytes>},
      {names[2], KeyType::kInt, 1, 1024, 0.0, 0.0, true, {}, {}, "", docs[2], set_at<&RunParams::cache, table, &CacheParams::ways>, get_at<&RunParams::cache, table, &CacheParams::ways>},
      {names[3], KeyType::kInt, 1, 64, 0.0, 0.0, true, {}, {}, "", docs[3], set_at<&RunParams::cache, table, &CacheParams::banks>, get_at<&RunParams::cache, table, &CacheParams::banks>},
      {names[4], KeyType::kChoice, 0, 0, 0.0, 0.0, false, {}, kReplacementNames, "", docs[4], set_at<&RunParams::cache, table, &CacheParams::replacement>, get_at<&RunParams::cache, table, &CacheParams::replacement>},
      {names[5], KeyType::kInt, 1, 64, 0.0, 0.0, false, {}, {}, "cycles", docs[5], set_at<&RunParams::cache, table, &CacheParams::hit_latency>, get_at<&RunParams::cache, table, &CacheParams::hit_latency>},
      {names[6], KeyType::kInt, 1, 256, 0.0, 0.0, false, {}, {}, "", docs[6], set_at<&RunParams::cache, table, &CacheParams::mshrs>, get_at<&RunParams::cache, table, &CacheParams::mshrs>},
  }};
}
inline constexpr const char* kCacheKeyNames[3][7] = {
    {"cache.node.size_bytes", "cache.node.line_bytes", "cache.node.ways", "cache.node.banks", "cache.node.replacement", "cache.node.hit_latency", "cache.node.mshrs"},
    {"cache.index.size_bytes", "cache.index.line_bytes", "cache.index.ways", "cache.index.banks", "cache.index.replacement", "cache.index.hit_latency", "cache.index.mshrs"},
    {"cache.vertex.size_bytes", "cache.vertex.line_bytes", "cache.vertex.ways", "cache.vertex.banks", "cache.vertex.replacement", "cache.vertex.hit_latency", "cache.vertex.mshrs"},
};
inline constexpr const char* kCacheKeyDocs[3][7] = {
    {"node cache capacity", "node cache line (64: one BVH node)", "node cache associativity", "node cache banks (line-interleaved)", "node cache replacement policy", "node cache hit latency", "node cache outstanding line misses"},
    {"triangle-index cache capacity", "triangle-index cache line", "triangle-index cache associativity", "triangle-index cache banks (line-interleaved)", "triangle-index cache replacement policy", "triangle-index cache hit latency", "triangle-index cache outstanding line misses"},
    {"vertex cache capacity", "vertex cache line", "vertex cache associativity", "vertex cache banks (line-interleaved)", "vertex cache replacement policy", "vertex cache hit latency", "vertex cache outstanding line misses"},
};

inline constexpr auto kRunKeys = join(
    std::to_array<RunKey>({
        {"iu.fold", KeyType::kInt, 0, 0, 0.0, 0.0, false, kIuFoldValues, {}, "", "1: 2 cross + 4 dot modules; 2: 1 cross + 2 dot, odd/even phases", set_at<&RunParams::iu, &RunParams::Iu::fold>, get_at<&RunParams::iu, &RunParams::Iu::fold>},
        {"iu.cull", KeyType::kBool, 0, 0, 0.0, 0.0, false, {}, {}, "", "frustum culling shares the core multipliers", set_at<&RunParams::iu, &RunParams::Iu::cull>, get_at<&RunParams::iu, &RunParams::Iu::cull>},
        {"iu.add_stages", KeyType::kInt, 0, 8, 0.0, 0.0, false, {}, {}, "cycles", "pipeline registers inside one FP adder/subtractor", set_at<&RunParams::iu, &RunParams::Iu::add_stages>, get_at<&RunParams::iu, &RunParams::Iu::add_stages>},
        {"iu.mul_stages", KeyType::kInt, 0, 8, 0.0, 0.0, false, {}, {}, "cycles", "pipeline registers inside one FP multiplier", set_at<&RunParams::iu, &RunParams::Iu::mul_stages>, get_at<&RunParams::iu, &RunParams::Iu::mul_stages>},
        {"iu.rec_stages", KeyType::kInt, 0, 8, 0.0, 0.0, false, {}, {}, "cycles", "pipeline registers inside the reciprocal unit", set_at<&RunParams::iu, &RunParams::Iu::rec_stages>, get_at<&RunParams::iu, &RunParams::Iu::rec_stages>},
        {"iu.cmp_stages", KeyType::kInt, 0, 8, 0.0, 0.0, false, {}, {}, "cycles", "comparator registers (0: combinational, registered by the stage around them)", set_at<&RunParams::iu, &RunParams::Iu::cmp_stages>, get_at<&RunParams::iu, &RunParams::Iu::cmp_stages>},
        {"iu.tag_bits", KeyType::kInt, 1, 16, 0.0, 0.0, false, {}, {}, "bits", "thread tag width: 2^tag_bits rays in flight (64)", set_at<&RunParams::iu, &RunParams::Iu::tag_bits>, get_at<&RunParams::iu, &RunParams::Iu::tag_bits>},
        {"traversal.stack_depth", KeyType::kInt, 1, 1024, 0.0, 0.0, false, {}, {}, "entries", "logical depth of each thread's traversal stack (>= bvh.max_depth)", set_at<&RunParams::traversal, &RunParams::Traversal::stack_depth>, get_at<&RunParams::traversal, &RunParams::Traversal::stack_depth>},
        {"render.tile", KeyType::kInt, 1, 256, 0.0, 0.0, false, {}, {}, "pixels", "primary rays are generated in tile x tile blocks", set_at<&RunParams::render, &RunParams::Render::tile>, get_at<&RunParams::render, &RunParams::Render::tile>},
        {"sim.threads", KeyType::kInt, 1, 65536, 0.0, 0.0, false, {}, {}, "", "ray threads (packets) in flight", set_at<&RunParams::sim, &RunParams::Sim::threads>, get_at<&RunParams::sim, &RunParams::Sim::threads>},
        {"sim.packet_width", KeyType::kInt, 1, 8, 0.0, 0.0, true, {}, {}, "", "a packet is packet_width x packet_width primary rays (1 = no packets)", set_at<&RunParams::sim, &RunParams::Sim::packet_width>, get_at<&RunParams::sim, &RunParams::Sim::packet_width>},
        {"sim.cull_min_rays", KeyType::kInt, 1, 64, 0.0, 0.0, false, {}, {}, "rays", "a packet frustum-culls a node only when >= this many rays are active", set_at<&RunParams::sim, &RunParams::Sim::cull_min_rays>, get_at<&RunParams::sim, &RunParams::Sim::cull_min_rays>},
        {"sim.units", KeyType::kInt, 1, 1024, 0.0, 0.0, false, {}, {}, "", "ray tracing units sharing one DRAM bus (each has its own caches)", set_at<&RunParams::sim, &RunParams::Sim::units>, get_at<&RunParams::sim, &RunParams::Sim::units>},
        {"sim.traversal_units", KeyType::kInt, 1, 8, 0.0, 0.0, false, {}, {}, "", "TU pipelines per ray tracing unit, one node step per cycle each", set_at<&RunParams::sim, &RunParams::Sim::traversal_units>, get_at<&RunParams::sim, &RunParams::Sim::traversal_units>},
        {"sim.leaf_overlap", KeyType::kBool, 0, 0, 0.0, 0.0, false, {}, {}, "", "a thread pops on while its leaf's tests are in the IU", set_at<&RunParams::sim, &RunParams::Sim::leaf_overlap>, get_at<&RunParams::sim, &RunParams::Sim::leaf_overlap>},
        {"sim.stack_entries", KeyType::kInt, 1, 1024, 0.0, 0.0, false, {}, {}, "entries", "on-chip entries of each thread's stack (<= traversal.stack_depth)", set_at<&RunParams::sim, &RunParams::Sim::stack_entries>, get_at<&RunParams::sim, &RunParams::Sim::stack_entries>},
        {"sim.clock_mhz", KeyType::kReal, 0, 0, 1.0, 10000.0, false, {}, {}, "MHz", "unit clock used only when no synthesis result gives fmax", set_at<&RunParams::sim, &RunParams::Sim::clock_mhz>, get_at<&RunParams::sim, &RunParams::Sim::clock_mhz>},
        {"sim.placement_utilization", KeyType::kReal, 0, 0, 0.01, 1.0, false, {}, {}, "", "area model: standard-cell area / placement utilization = block area", set_at<&RunParams::sim, &RunParams::Sim::placement_utilization>, get_at<&RunParams::sim, &RunParams::Sim::placement_utilization>},
        {"sim.sram_um2_per_bit", KeyType::kReal, 0, 0, 0.001, 1000.0, false, {}, {}, "um^2/bit", "area model: single-port SRAM macro area per bit", set_at<&RunParams::sim, &RunParams::Sim::sram_um2_per_bit>, get_at<&RunParams::sim, &RunParams::Sim::sram_um2_per_bit>},
        {"sim.sram_2p_um2_per_bit", KeyType::kReal, 0, 0, 0.001, 1000.0, false, {}, {}, "um^2/bit", "area model: two-port SRAM macro area per bit", set_at<&RunParams::sim, &RunParams::Sim::sram_2p_um2_per_bit>, get_at<&RunParams::sim, &RunParams::Sim::sram_2p_um2_per_bit>},
    }),
    cache_keys<&RunParams::Cache::node>(kCacheKeyNames[0], kCacheKeyDocs[0]),
    cache_keys<&RunParams::Cache::index>(kCacheKeyNames[1], kCacheKeyDocs[1]),
    cache_keys<&RunParams::Cache::vertex>(kCacheKeyNames[2], kCacheKeyDocs[2]),
    std::to_array<RunKey>({
        {"dram.latency_ns", KeyType::kReal, 0, 0, 0.0, 1000000.0, false, {}, {}, "ns", "request to first byte", set_at<&RunParams::dram, &RunParams::Dram::latency_ns>, get_at<&RunParams::dram, &RunParams::Dram::latency_ns>},
        {"dram.bandwidth_gbps", KeyType::kReal, 0, 0, 0.001, 100000.0, false, {}, {}, "GB/s", "bus cap, 1e9 bytes/s", set_at<&RunParams::dram, &RunParams::Dram::bandwidth_gbps>, get_at<&RunParams::dram, &RunParams::Dram::bandwidth_gbps>},
    }));

}  // namespace trisect::cfg
