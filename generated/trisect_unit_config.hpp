// generated from config/trisect.toml by tools/gen_config.py: do not edit
#pragma once

#include <cstdint>

namespace trisect::cfg {

// ---- derived quantities of the whole unit (tools/gen_config.py DERIVED, scope unit) ----
// Rays a visit needs before its leader probes alone (trisect_rtu's ProbeMin): at least sim.cull_min_rays and more than the node step's latency, since a probe costs a round trip through the node step that fewer rays would not win back.
constexpr std::uint32_t probe_min(std::uint32_t cull_min_rays, std::uint32_t tu_latency) {
  return ((cull_min_rays > tu_latency) ? cull_min_rays : (tu_latency + 1u));
}

// 1 if the unit builds frustum culling (trisect_rtu's Culling): iu.cull is set and a packet of packet_width^2 rays can hold a probe's probe_rays (probe_min) rays; else no culling logic exists, the IU's culling datapath included.
constexpr std::uint32_t culling_built(std::uint32_t iu_cull, std::uint32_t probe_rays, std::uint32_t packet_width) {
  return (((iu_cull != 0u) && (probe_rays <= (packet_width * packet_width))) ? 1u : 0u);
}

}  // namespace trisect::cfg
