// Sizes of the traversal stack store (trisect_stack, docs/storage.md "Traversal stack"),
// shared by the module and whoever sets up the memory port's refill reader
// (RdLineBytes[0] = refill_bytes(...)): one formula in one place.
package trisect_stack_pkg;

  // Request operations.
  typedef enum logic [1:0] {
    OpPush  = 2'd0,
    OpPop   = 2'd1,
    OpClear = 2'd2
  } stack_op_e;

  function automatic int unsigned pow2_ceil(input int unsigned x);
    int unsigned p = 1;
    while (p < x) p = p * 2;
    return p;
  endfunction

  // Bytes an entry occupies: ref, tnear per ray, ray mask (bytes 0..3, 4..4P+3, then the mask).
  function automatic int unsigned used_bytes(input int unsigned p);
    return 4 + 4 * p + (p + 7) / 8;
  endfunction

  // Bytes of an entry in memory: the power of two >= used_bytes (level k of thread t at
  // stack base + (t * Depth + k) * entry_bytes).
  function automatic int unsigned entry_bytes(input int unsigned p);
    return pow2_ceil(used_bytes(p));
  endfunction

  // Entries of one refill burst: OnChip, at least one beat, at most one 4 KB page and 256
  // beats (all powers of two). The burst is aligned to its size.
  function automatic int unsigned refill_entries(input int unsigned p, input int unsigned on_chip,
                                                 input int unsigned data_width);
    int unsigned bb, eb, max_bytes, re;
    bb = data_width / 8;
    eb = entry_bytes(p);
    max_bytes = (256 * bb < 4096) ? 256 * bb : 4096;
    re = on_chip;
    if (eb < bb && bb / eb > re) re = bb / eb;
    if (re * eb > max_bytes) re = max_bytes / eb;
    return re;
  endfunction

  // RdLineBytes of the memory port's refill reader (reader 0).
  function automatic int unsigned refill_bytes(input int unsigned p, input int unsigned on_chip,
                                               input int unsigned data_width);
    return refill_entries(p, on_chip, data_width) * entry_bytes(p);
  endfunction

endpackage
