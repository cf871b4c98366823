// Synchronous FIFO, Depth entries of Width bits, registered storage (no bypass: data
// written in cycle c is visible from cycle c+1). The writer must not push when full; the
// intersection unit guarantees that with its credit counter. Data reads as zero while the
// FIFO is empty so no undefined storage bit can reach an output.
//
// EarlyWidth > 0: the top EarlyWidth bits of an entry are written ahead, at allocation
// (alloc_i, early_i, in entry order), the rest at push_i; data_i then carries only the low
// Width - EarlyWidth bits. The writer allocates each entry before pushing it and never holds
// more than Depth allocated entries. (The IU allocates at acceptance, so a request's tag and
// id wait in the FIFO entry instead of in a delay line.)
module trisect_fifo #(
  parameter int unsigned Width = 32,
  parameter int unsigned Depth = 4,
  parameter int unsigned EarlyWidth = 0,
  localparam int unsigned LateWidth = Width - EarlyWidth,
  localparam int unsigned EarlyPort = (EarlyWidth > 0) ? EarlyWidth : 1,
  localparam int unsigned PtrBits = (Depth > 1) ? $clog2(Depth) : 1,
  localparam int unsigned CntBits = $clog2(Depth + 1)
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               alloc_i,
  input  logic [EarlyPort-1:0] early_i,
  input  logic               push_i,
  input  logic [LateWidth-1:0] data_i,
  input  logic               pop_i,
  output logic               valid_o,
  output logic [Width-1:0]   data_o,
  output logic [CntBits-1:0] count_o
);

  logic [Depth-1:0][LateWidth-1:0] mem_q;
  logic [PtrBits-1:0] wptr_q, rptr_q;
  logic [Width-1:0]   entry;
  logic [CntBits-1:0] count_q;
  logic pop;

  assign valid_o = (count_q != '0);
  assign pop     = pop_i && valid_o;
  assign data_o  = valid_o ? entry : '0;
  assign count_o = count_q;

  function automatic logic [PtrBits-1:0] next_ptr(input logic [PtrBits-1:0] p);
    return (p == PtrBits'(Depth - 1)) ? '0 : p + PtrBits'(1);
  endfunction

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      wptr_q  <= '0;
      rptr_q  <= '0;
      count_q <= '0;
    end else begin
      if (push_i) begin
        wptr_q <= next_ptr(wptr_q);
      end
      if (pop) begin
        rptr_q <= next_ptr(rptr_q);
      end
      count_q <= count_q + CntBits'(push_i) - CntBits'(pop);
    end
  end

  always_ff @(posedge clk_i) begin
    if (push_i) begin
      mem_q[wptr_q] <= data_i;
    end
  end

  if (EarlyWidth > 0) begin : gen_early
    logic [Depth-1:0][EarlyWidth-1:0] early_q;
    logic [PtrBits-1:0] aptr_q;
    always_ff @(posedge clk_i) begin
      if (!rst_ni) begin
        aptr_q <= '0;
      end else if (alloc_i) begin
        aptr_q <= next_ptr(aptr_q);
      end
    end
    always_ff @(posedge clk_i) begin
      if (alloc_i) begin
        early_q[aptr_q] <= early_i;
      end
    end
    assign entry = {early_q[rptr_q], mem_q[rptr_q]};
  end else begin : gen_no_early
    logic unused_early;
    assign unused_early = ^{alloc_i, early_i};
    assign entry = mem_q[rptr_q];
  end

`ifndef SYNTHESIS
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      assert (!(push_i && !pop && (count_q == CntBits'(Depth))))
        else $error("trisect_fifo: push into a full FIFO");
    end
  end
`endif

endmodule
