// The unit engine of the simulator: a cycle-stepped model of the RTL unit rtl/trisect_rtu.sv
// (docs/simulator.md "Following the RTL"). Every cycle it evaluates the thread scheduler
// (rtl/trisect_sched.sv: the thread states of docs/unit.md, the thread-id queues, six or with
// culling eight, the ray loader, the IU feeder, the stack port, the record sender, the plane
// slots and trisect_frustum's timing) and the blocks' cycle models, one per RTL block:
// raygen_ref (trisect_raygen), Cache (trisect_cache x 3), tu_ctrl_ref (trisect_tu_ctrl),
// stack_ref (trisect_stack), leaf_ref (trisect_leaf_fetch), the IU's acceptance and latency
// (trisect_iu), result_ref (trisect_result_wr) and MemPort (trisect_mem_port in front of the
// frame harness's AXI memory, verif/axi_mem.hpp).
//
// Scope: the configurations the RTL implements (one unit, one traversal unit, no leaf
// overlap; frustum culling as trisect_sched does it, docs/unit.md "Frustum culling");
// simulate_rays() sends the others to the exploration engine of sim.cpp ("simulator only").
#pragma once

#include <string>
#include <vector>

#include "sim/sim.hpp"

namespace trisect::sim {

// "" when the unit engine models `cfg`, else why not (a simulator-only option).
std::string unit_engine_unsupported(const SimConfig& cfg);

// "" when the RTL unit builds `cfg` (the unit engine models it and the RTL elaborates it),
// else why not.
std::string rtl_unsupported(const SimConfig& cfg);

// Cycles from CTRL.START being written (the frame harness's count) to the unit's first
// cycle of the frame (FStart): the control slave's pulse, the pending start, the reset cycle.
inline constexpr std::uint64_t kFrameStartCycles = 3;

SimResult simulate_unit(const bvh::Bvh& bvh, const std::vector<model::Ray>& rays, std::uint32_t width,
                        std::uint32_t height, const SimConfig& cfg, const Progress& progress,
                        const Interrupt& interrupt);

}  // namespace trisect::sim
