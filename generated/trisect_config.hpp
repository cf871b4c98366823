// generated from config/trisect.toml by tools/gen_config.py: do not edit
#pragma once
#include <cstdint>

namespace trisect::cfg {

inline constexpr std::uint32_t kFpExpBits = 8u;
inline constexpr std::uint32_t kFpManBits = 23u;
inline constexpr std::uint32_t kFpCanonicalNan = 2143289344u;
inline constexpr std::uint32_t kRecIndexBits = 7u;
inline constexpr std::uint32_t kRecC0FracBits = 28u;
inline constexpr std::uint32_t kRecC1FracBits = 19u;
inline constexpr std::uint32_t kRecC2FracBits = 12u;
inline constexpr std::uint32_t kRecSqDropBits = 14u;
inline constexpr std::uint32_t kIuFold = 2u;
inline constexpr bool kIuCull = true;
inline constexpr std::uint32_t kIuAddStages = 2u;
inline constexpr std::uint32_t kIuMulStages = 2u;
inline constexpr std::uint32_t kIuRecStages = 3u;
inline constexpr std::uint32_t kIuCmpStages = 0u;
inline constexpr std::uint32_t kIuTagBits = 6u;
inline constexpr std::uint32_t kBvhMaxLeafSize = 6u;
inline constexpr std::uint32_t kBvhSahBins = 16u;
inline constexpr double kBvhCostTraversal = 1.0;
inline constexpr double kBvhCostIntersect = 1.0;
inline constexpr std::uint32_t kBvhMaxDepth = 64u;
inline constexpr std::uint32_t kBvhNodeBytes = 64u;
inline constexpr std::uint32_t kBvhIndexBytes = 12u;
inline constexpr std::uint32_t kBvhVertexBytes = 12u;
inline constexpr std::uint32_t kTraversalStackDepth = 64u;
inline constexpr std::uint32_t kTraversalLatency = 9u;
inline constexpr std::uint32_t kRenderWidth = 512u;
inline constexpr std::uint32_t kRenderHeight = 384u;
inline constexpr std::uint32_t kRenderTile = 8u;
inline constexpr std::uint32_t kSimThreads = 8u;
inline constexpr std::uint32_t kSimPacketWidth = 2u;
inline constexpr std::uint32_t kSimCullMinRays = 2u;
inline constexpr std::uint32_t kSimUnits = 1u;
inline constexpr std::uint32_t kSimTraversalUnits = 1u;
inline constexpr bool kSimLeafOverlap = false;
inline constexpr std::uint32_t kSimStackEntries = 4u;
inline constexpr double kSimClockMhz = 100.0;
inline constexpr double kSimPlacementUtilization = 0.7;
inline constexpr double kSimSramUm2PerBit = 9.63;
inline constexpr double kSimSram2pUm2PerBit = 17.37;
inline constexpr std::uint32_t kCacheNodeSizeBytes = 4096u;
inline constexpr std::uint32_t kCacheNodeLineBytes = 64u;
inline constexpr std::uint32_t kCacheNodeWays = 8u;
inline constexpr std::uint32_t kCacheNodeBanks = 1u;
inline constexpr const char* kCacheNodeReplacement = "lru";
inline constexpr std::uint32_t kCacheNodeHitLatency = 1u;
inline constexpr std::uint32_t kCacheNodeMshrs = 8u;
inline constexpr std::uint32_t kCacheIndexSizeBytes = 1024u;
inline constexpr std::uint32_t kCacheIndexLineBytes = 32u;
inline constexpr std::uint32_t kCacheIndexWays = 4u;
inline constexpr std::uint32_t kCacheIndexBanks = 1u;
inline constexpr const char* kCacheIndexReplacement = "lru";
inline constexpr std::uint32_t kCacheIndexHitLatency = 1u;
inline constexpr std::uint32_t kCacheIndexMshrs = 8u;
inline constexpr std::uint32_t kCacheVertexSizeBytes = 1024u;
inline constexpr std::uint32_t kCacheVertexLineBytes = 32u;
inline constexpr std::uint32_t kCacheVertexWays = 4u;
inline constexpr std::uint32_t kCacheVertexBanks = 2u;
inline constexpr const char* kCacheVertexReplacement = "lru";
inline constexpr std::uint32_t kCacheVertexHitLatency = 1u;
inline constexpr std::uint32_t kCacheVertexMshrs = 8u;
inline constexpr double kDramLatencyNs = 60.0;
inline constexpr double kDramBandwidthGbps = 6.4;

inline constexpr std::uint32_t kRecC0[128] = {
    0x0ff00ff0u, 0x0fd08e55u, 0x0fb18856u, 0x0f92fb22u, 0x0f74e3fcu, 0x0f57403du, 0x0f3a0d53u, 0x0f1d48bdu,
    0x0f00f00fu, 0x0ee500eeu, 0x0ec97912u, 0x0eae5640u, 0x0e939652u, 0x0e79372eu, 0x0e5f36cbu, 0x0e45932du,
    0x0e2c4a69u, 0x0e135a9du, 0x0dfac1f7u, 0x0de27eb3u, 0x0dca8f16u, 0x0db2f172u, 0x0d9ba425u, 0x0d84a599u,
    0x0d6df440u, 0x0d578e98u, 0x0d417329u, 0x0d2ba084u, 0x0d161544u, 0x0d00d00du, 0x0cebcf8cu, 0x0cd71275u,
    0x0cc29787u, 0x0cae5d86u, 0x0c9a6340u, 0x0c86a789u, 0x0c73293du, 0x0c5fe740u, 0x0c4ce07bu, 0x0c3a13deu,
    0x0c278061u, 0x0c152501u, 0x0c0300c0u, 0x0bf112a9u, 0x0bdf59c9u, 0x0bcdd536u, 0x0bbc8409u, 0x0bab6561u,
    0x0b9a7863u, 0x0b89bc37u, 0x0b79300bu, 0x0b68d313u, 0x0b58a485u, 0x0b48a39du, 0x0b38cf9bu, 0x0b2927c3u,
    0x0b19ab5cu, 0x0b0a59b4u, 0x0afb321au, 0x0aec33e2u, 0x0add5e63u, 0x0aceb0f9u, 0x0ac02b01u, 0x0ab1cbddu,
    0x0aa392f3u, 0x0a957fabu, 0x0a879171u, 0x0a79c7b1u, 0x0a6c21dfu, 0x0a5e9f6fu, 0x0a513fd7u, 0x0a440291u,
    0x0a36e71au, 0x0a29ecf1u, 0x0a1d1398u, 0x0a105a93u, 0x0a03c169u, 0x09f747a1u, 0x09eaecc9u, 0x09deb06du,
    0x09d2921cu, 0x09c6916au, 0x09baade9u, 0x09aee730u, 0x09a33cd6u, 0x0997ae77u, 0x098c3bacu, 0x0980e415u,
    0x0975a751u, 0x096a8501u, 0x095f7cc7u, 0x09548e49u, 0x0949b92eu, 0x093efd1cu, 0x093459beu, 0x0929cebfu,
    0x091f5bccu, 0x09150091u, 0x090abcc0u, 0x09009009u, 0x08f67a1eu, 0x08ec7ab4u, 0x08e2917eu, 0x08d8be34u,
    0x08cf008du, 0x08c55842u, 0x08bbc50du, 0x08b246a8u, 0x08a8dcd2u, 0x089f8747u, 0x089645c5u, 0x088d180du,
    0x0883fddfu, 0x087af6fdu, 0x0872032bu, 0x0869222bu, 0x086053c3u, 0x085797b9u, 0x084eedd3u, 0x084655dau,
    0x083dcf95u, 0x08355aceu, 0x082cf750u, 0x0824a4e6u, 0x081c635cu, 0x0814327eu, 0x080c121bu, 0x08040201u,
};

inline constexpr std::uint32_t kRecC1[128] = {
    0x0007f018u, 0x0007d0d5u, 0x0007b249u, 0x0007946fu, 0x00077741u, 0x00075abau, 0x00073ed6u, 0x0007238fu,
    0x000708e1u, 0x0006eec8u, 0x0006d53eu, 0x0006bc41u, 0x0006a3ccu, 0x00068bdbu, 0x0006746bu, 0x00065d78u,
    0x000646feu, 0x000630fbu, 0x00061b6bu, 0x0006064au, 0x0005f196u, 0x0005dd4du, 0x0005c96au, 0x0005b5ecu,
    0x0005a2d0u, 0x00059013u, 0x00057db3u, 0x00056baeu, 0x00055a01u, 0x000548a9u, 0x000537a5u, 0x000526f3u,
    0x00051691u, 0x0005067cu, 0x0004f6b3u, 0x0004e734u, 0x0004d7fdu, 0x0004c90du, 0x0004ba61u, 0x0004abf8u,
    0x00049dd1u, 0x00048feau, 0x00048241u, 0x000474d5u, 0x000467a5u, 0x00045aafu, 0x00044df1u, 0x0004416cu,
    0x0004351cu, 0x00042902u, 0x00041d1cu, 0x00041168u, 0x000405e7u, 0x0003fa95u, 0x0003ef74u, 0x0003e480u,
    0x0003d9bau, 0x0003cf21u, 0x0003c4b3u, 0x0003ba70u, 0x0003b056u, 0x0003a666u, 0x00039c9du, 0x000392fbu,
    0x00038980u, 0x0003802au, 0x000376f9u, 0x00036decu, 0x00036503u, 0x00035c3bu, 0x00035396u, 0x00034b12u,
    0x000342afu, 0x00033a6bu, 0x00033247u, 0x00032a41u, 0x00032259u, 0x00031a8fu, 0x000312e2u, 0x00030b51u,
    0x000303dcu, 0x0002fc82u, 0x0002f543u, 0x0002ee1eu, 0x0002e713u, 0x0002e021u, 0x0002d948u, 0x0002d287u,
    0x0002cbdfu, 0x0002c54du, 0x0002bed3u, 0x0002b86fu, 0x0002b222u, 0x0002abeau, 0x0002a5c8u, 0x00029fbbu,
    0x000299c2u, 0x000293deu, 0x00028e0eu, 0x00028851u, 0x000282a8u, 0x00027d11u, 0x0002778du, 0x0002721bu,
    0x00026cbbu, 0x0002676du, 0x00026230u, 0x00025d05u, 0x000257e9u, 0x000252dfu, 0x00024de5u, 0x000248fau,
    0x0002441fu, 0x00023f54u, 0x00023a98u, 0x000235eau, 0x0002314cu, 0x00022cbcu, 0x0002283au, 0x000223c6u,
    0x00021f5fu, 0x00021b06u, 0x000216bbu, 0x0002127cu, 0x00020e4bu, 0x00020a26u, 0x0002060eu, 0x00020202u,
};

inline constexpr std::uint32_t kRecC2[128] = {
    0x00000fd0u, 0x00000f73u, 0x00000f19u, 0x00000ec2u, 0x00000e6du, 0x00000e1au, 0x00000dcau, 0x00000d7du,
    0x00000d31u, 0x00000ce8u, 0x00000ca1u, 0x00000c5cu, 0x00000c19u, 0x00000bd8u, 0x00000b99u, 0x00000b5bu,
    0x00000b1fu, 0x00000ae5u, 0x00000aacu, 0x00000a75u, 0x00000a3fu, 0x00000a0bu, 0x000009d8u, 0x000009a6u,
    0x00000976u, 0x00000947u, 0x00000919u, 0x000008edu, 0x000008c1u, 0x00000897u, 0x0000086du, 0x00000845u,
    0x0000081eu, 0x000007f7u, 0x000007d2u, 0x000007adu, 0x0000078au, 0x00000767u, 0x00000745u, 0x00000724u,
    0x00000704u, 0x000006e4u, 0x000006c5u, 0x000006a7u, 0x00000689u, 0x0000066du, 0x00000651u, 0x00000635u,
    0x0000061au, 0x00000600u, 0x000005e6u, 0x000005cdu, 0x000005b5u, 0x0000059du, 0x00000585u, 0x0000056eu,
    0x00000558u, 0x00000542u, 0x0000052cu, 0x00000517u, 0x00000502u, 0x000004eeu, 0x000004dbu, 0x000004c7u,
    0x000004b4u, 0x000004a2u, 0x0000048fu, 0x0000047eu, 0x0000046cu, 0x0000045bu, 0x0000044au, 0x0000043au,
    0x0000042au, 0x0000041au, 0x0000040au, 0x000003fbu, 0x000003ecu, 0x000003deu, 0x000003d0u, 0x000003c1u,
    0x000003b4u, 0x000003a6u, 0x00000399u, 0x0000038cu, 0x0000037fu, 0x00000373u, 0x00000366u, 0x0000035au,
    0x0000034eu, 0x00000343u, 0x00000337u, 0x0000032cu, 0x00000321u, 0x00000316u, 0x0000030cu, 0x00000301u,
    0x000002f7u, 0x000002edu, 0x000002e3u, 0x000002dau, 0x000002d0u, 0x000002c7u, 0x000002bdu, 0x000002b4u,
    0x000002abu, 0x000002a3u, 0x0000029au, 0x00000292u, 0x00000289u, 0x00000281u, 0x00000279u, 0x00000271u,
    0x0000026au, 0x00000262u, 0x0000025au, 0x00000253u, 0x0000024cu, 0x00000245u, 0x0000023eu, 0x00000237u,
    0x00000230u, 0x00000229u, 0x00000222u, 0x0000021cu, 0x00000216u, 0x0000020fu, 0x00000209u, 0x00000203u,
};

}  // namespace trisect::cfg
