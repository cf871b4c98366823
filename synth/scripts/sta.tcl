# Step 3 of `trisect synth`: static timing of the mapped netlist with OpenSTA.
# Typical corner, ideal clock, no wire load (the SKY130 liberty has none; the same is applied
# to SG13G2). The wrapper registers every port, so every path is register to register.
read_liberty ${lib}
read_verilog ${netlist}
link_design ${wrap_top}
create_clock -name clk -period ${period_ns} [get_ports clk_i]
set data_inputs [delete_from_list [all_inputs] [get_ports clk_i]]
set_input_delay 0 -clock clk $$data_inputs
set_output_delay 0 -clock clk [all_outputs]
set_driving_cell -lib_cell ${driver} -pin ${driver_pin} $$data_inputs
set_load ${load_pf} [all_outputs]
puts "TRISECT-BEGIN-PATH"
report_checks -path_delay max -group_count 1 -digits 4 -fields {fanout}
puts "TRISECT-END-PATH"
# worst_slack_cmd returns seconds (SI units), independent of the liberty time unit.
puts "TRISECT worst_slack_s [sta::worst_slack_cmd max]"
report_tns -digits 4
