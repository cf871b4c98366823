// Fixed-latency pipeline register chain with a valid bit.
//
// Depth = 0 is a wire. The valid bits are reset (synchronously, active low); the data
// registers are not, to save area: data is only ever consumed while its valid bit is set,
// and a valid slot always carries data computed from defined inputs.
module trisect_pipe #(
  parameter int unsigned Width = 32,
  parameter int unsigned Depth = 1
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic             valid_i,
  input  logic [Width-1:0] data_i,
  output logic             valid_o,
  output logic [Width-1:0] data_o
);

  if (Depth == 0) begin : gen_wire
    // A zero-stage pipe has no registers: clock and reset are legitimately unused.
    logic unused_clk_rst;
    assign unused_clk_rst = clk_i ^ rst_ni;
    assign valid_o = valid_i;
    assign data_o  = data_i;
  end else begin : gen_regs
    logic [Depth-1:0]            valid_q;
    logic [Depth-1:0][Width-1:0] data_q;

    always_ff @(posedge clk_i) begin
      if (!rst_ni) begin
        valid_q <= '0;
      end else begin
        valid_q[0] <= valid_i;
        for (int unsigned i = 1; i < Depth; i++) begin
          valid_q[i] <= valid_q[i-1];
        end
      end
    end

    always_ff @(posedge clk_i) begin
      data_q[0] <= data_i;
      for (int unsigned i = 1; i < Depth; i++) begin
        data_q[i] <= data_q[i-1];
      end
    end

    assign valid_o = valid_q[Depth-1];
    assign data_o  = data_q[Depth-1];
  end

endmodule
