// generated from config/trisect.toml by tools/gen_config.py: do not edit
package trisect_unit_pkg;

  // ---- derived quantities of the whole unit (tools/gen_config.py DERIVED, scope unit) ----
  // Rays a visit needs before its leader probes alone (trisect_rtu's ProbeMin): at least sim.cull_min_rays and more than the node step's latency, since a probe costs a round trip through the node step that fewer rays would not win back.
  function automatic int unsigned probe_min(input int unsigned cull_min_rays, input int unsigned tu_latency);
    return ((cull_min_rays > tu_latency) ? cull_min_rays : (tu_latency + 1));
  endfunction

  // 1 if the unit builds frustum culling (trisect_rtu's Culling): iu.cull is set and a packet of packet_width^2 rays can hold a probe's probe_rays (probe_min) rays; else no culling logic exists, the IU's culling datapath included.
  function automatic int unsigned culling_built(input int unsigned iu_cull, input int unsigned probe_rays, input int unsigned packet_width);
    return (((iu_cull != 0) && (probe_rays <= (packet_width * packet_width))) ? 1 : 0);
  endfunction

  // ---- sizes of the unit's blocks (config/trisect.toml, used_by = ["unit", ...]) ----
  localparam int unsigned BvhMaxLeafSize = 6;
  localparam int unsigned BvhNodeBytes = 64;
  localparam int unsigned BvhIndexBytes = 12;
  localparam int unsigned BvhVertexBytes = 12;
  localparam int unsigned TraversalStackDepth = 64;
  localparam int unsigned RaygenLanes = 1;
  localparam int unsigned LeafSlots = 1;
  localparam int unsigned RenderTile = 8;
  localparam int unsigned SimThreads = 8;
  localparam int unsigned SimPacketWidth = 2;
  localparam int unsigned SimCullMinRays = 2;
  localparam int unsigned SimStackEntries = 4;
  localparam int unsigned StorageFlopMaxBits = 16384;
  localparam int unsigned CacheNodeSizeBytes = 4096;
  localparam int unsigned CacheNodeLineBytes = 64;
  localparam int unsigned CacheNodeWays = 8;
  localparam int unsigned CacheNodeBanks = 1;
  // CacheNodeReplacement: index into lru, fifo, random
  localparam int unsigned CacheNodeReplacement = 0;
  localparam int unsigned CacheNodeHitLatency = 1;
  localparam int unsigned CacheNodeMshrs = 1;
  localparam int unsigned CacheIndexSizeBytes = 1024;
  localparam int unsigned CacheIndexLineBytes = 32;
  localparam int unsigned CacheIndexWays = 4;
  localparam int unsigned CacheIndexBanks = 1;
  // CacheIndexReplacement: index into lru, fifo, random
  localparam int unsigned CacheIndexReplacement = 0;
  localparam int unsigned CacheIndexHitLatency = 1;
  localparam int unsigned CacheIndexMshrs = 1;
  localparam int unsigned CacheVertexSizeBytes = 1024;
  localparam int unsigned CacheVertexLineBytes = 32;
  localparam int unsigned CacheVertexWays = 4;
  localparam int unsigned CacheVertexBanks = 2;
  // CacheVertexReplacement: index into lru, fifo, random
  localparam int unsigned CacheVertexReplacement = 0;
  localparam int unsigned CacheVertexHitLatency = 1;
  localparam int unsigned CacheVertexMshrs = 1;

endpackage
