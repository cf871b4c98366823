# Step 3 of `trisect synth`: static timing of the mapped netlist with OpenSTA.
# Typical corner, ideal clock, no wire load (the SKY130 liberty has none; the same is applied
# to SG13G2). The wrapper registers every port, so every path is register to register.
# Writes ${json}: the worst setup path as JSON (schema in docs/synthesis.md). Times come from
# the PathEnd methods, which return seconds whatever the liberty's time unit; point arrivals
# (get_property, in the library unit) are scaled by it.
read_liberty ${lib}
# the whole unit: the SRAM macros' abstract liberty (src/trisect/hw/synth/macros.py)
${read_macros}
read_verilog ${netlist}
link_design ${wrap_top}
create_clock -name clk -period ${period_ns} [get_ports clk_i]
set data_inputs [delete_from_list [all_inputs] [get_ports clk_i]]
set_input_delay 0 -clock clk $$data_inputs
set_output_delay 0 -clock clk [all_outputs]
set_driving_cell -lib_cell ${driver} -pin ${driver_pin} $$data_inputs
set_load ${load_pf} [all_outputs]

proc json_str {s} { return "\"[string map {\\ \\\\ \" \\\" \n \\n \t \\t} $$s]\"" }
proc ns {seconds} { return [format %.6f [expr {$$seconds * 1e9}]] }

# find_period 1 (the whole unit with the macros' datasheet arcs): the macros launch their
# read data from the falling clock edge, so a path's slack no longer grows one for one with
# the period and "period - slack" is not the minimum period. Search it instead: the worst
# slack is a concave piecewise-linear function of the period (slope 1 for full-cycle paths,
# 1/2 for half-cycle ones), so secant steps from the target period reach its zero in a few
# iterations; the path is then reported at that period.
if {${find_period}} {
  proc slack_at {T} {
    create_clock -name clk -period $$T [get_ports clk_i]
    return [expr {[sta::worst_slack_cmd max] * 1e9}]
  }
  set T0 ${period_ns}
  set s0 [slack_at $$T0]
  set T1 [expr {$$T0 - $$s0}]
  for {set i 0} {$$i < 12} {incr i} {
    set s1 [slack_at $$T1]
    if {abs($$s1) < 1e-4 || $$T1 == $$T0} { break }
    set slope [expr {($$s1 - $$s0) / ($$T1 - $$T0)}]
    if {$$slope < 0.25} { set slope 0.5 }
    set T2 [expr {$$T1 - $$s1 / $$slope}]
    set T0 $$T1; set s0 $$s1; set T1 $$T2
  }
  # a period with a non-negative worst slack: the slope is at least 1/2, so adding twice a
  # negative slack is enough (and over-estimates by at most that slack)
  set s1 [slack_at $$T1]
  if {$$s1 < 0} { set T1 [expr {$$T1 - 2 * $$s1}]; slack_at $$T1 }
  puts "minimum period with every constraint met: $$T1 ns"
}
set ends [find_timing_paths -path_delay max -group_count 1]
set f [open ${json} w]
if {[llength $$ends] == 0} {
  puts $$f "{\"schema\": 1, \"constrained\": false}"
} else {
  set pe [lindex $$ends 0]
  set unit [sta::unit_scale time]
  set points {}
  set cells {}
  foreach p [get_property $$pe points] {
    set pin [get_property $$p pin]
    set inst ""
    if {![$$pin is_top_level_port]} {
      set inst [get_full_name [$$pin instance]]
      if {[lsearch -exact $$cells $$inst] < 0} { lappend cells $$inst }
    }
    lappend points "{\"pin\": [json_str [get_full_name $$pin]], \"instance\": [json_str $$inst], \"arrival_ns\": [ns [expr {[get_property $$p arrival] * $$unit}]]}"
  }
  puts $$f "{\"schema\": 1, \"constrained\": true, \"period_ns\": [ns [$$pe target_clk_time]],"
  puts $$f " \"slack_ns\": [ns [$$pe slack]], \"arrival_ns\": [ns [$$pe data_arrival_time]],"
  puts $$f " \"required_ns\": [ns [$$pe data_required_time]], \"setup_ns\": [ns [$$pe margin]],"
  puts $$f " \"worst_slack_ns\": [ns [sta::worst_slack_cmd max]],"
  puts $$f " \"startpoint\": [json_str [get_full_name [get_property $$pe startpoint]]],"
  puts $$f " \"endpoint\": [json_str [get_full_name [get_property $$pe endpoint]]],"
  puts $$f " \"cells\": [llength $$cells], \"points\": \[[join $$points {, }]\]}"
}
close $$f
# The whole unit: the worst path to each of up to ${ends_count} endpoints (every block's own
# worst path, trisect.hw.synth.flow.block_paths); 0 for the other designs.
if {${ends_count} > 0} {
  set unit [sta::unit_scale time]
  set g [open ${ends} w]
  foreach pe [find_timing_paths -path_delay max -group_count ${ends_count} -endpoint_count 1 -unique_paths_to_endpoint] {
    puts $$g "[get_full_name [get_property $$pe endpoint]] [get_full_name [get_property $$pe startpoint]] [ns [expr {[get_property $$pe slack] * $$unit}]]"
  }
  close $$g
}
# the human-readable path, for the log only
report_checks -path_delay max -group_count 1 -digits 4
