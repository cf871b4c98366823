// The BVH node line and node reference of the unit's memory image (docs/bvh.md "Node format",
// cpp/bvh/bvh.hpp): a 64-byte line holds the two child boxes (bits 383:0, six binary32 each),
// the two child references (bits 447:384) and 8 zero bytes. A reference is an inner node's
// index, or a leaf (bit 31) of `count` triangles from triangle `first`; a leaf of count 0 is
// the padding child, never visited. One decoding for the scheduler and the traversal control.
package trisect_node_pkg;

  localparam int unsigned LineBits = 512;
  localparam int unsigned BoxBits  = 384;  // the two child boxes

  typedef struct packed {
    logic        leaf;
    logic [26:0] first;
    logic [3:0]  count;
  } node_ref_t;

  function automatic node_ref_t child_ref(input logic [LineBits-1:0] line, input int unsigned c);
    return node_ref_t'(line[BoxBits + 32 * c +: 32]);
  endfunction

  function automatic logic is_empty(input node_ref_t r);
    logic unused_first;
    unused_first = ^r.first;
    return r.leaf && r.count == 4'd0;
  endfunction

endpackage
