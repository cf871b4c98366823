// generated from config/trisect.toml by tools/gen_config.py: do not edit
package trisect_pkg;

  // ---- derived quantities (tools/gen_config.py DERIVED) ----
  // Cycles from the IU accepting a request to its result entering the output FIFO (rtl/trisect_iu.sv); the IU latency to out_valid is this + 1. Culling requests travel the same pipeline with the same latency.
  function automatic int unsigned iu_pipeline_latency(input int unsigned fold, input int unsigned add_stages, input int unsigned mul_stages, input int unsigned rec_stages, input int unsigned cmp_stages);
    int unsigned t_cross, t_dot, t_norm, rec_wait, t_scale, t_cmp;
    t_cross = add_stages;
    t_dot = ((t_cross + mul_stages) + add_stages);
    t_norm = ((t_dot + mul_stages) + (2 * add_stages));
    rec_wait = (((fold == 2) && (rec_stages == 0)) ? 1 : rec_stages);
    t_scale = (t_norm + rec_wait);
    t_cmp = ((t_scale + mul_stages) + add_stages);
    return (t_cmp + cmp_stages);
  endfunction

  // Cycles of one pipelined traversal node step, the slab test on both children (rtl/trisect_tu_step.sv): subtract, two multiplies, then three compare/select levels.
  function automatic int unsigned tu_latency(input int unsigned add_stages, input int unsigned mul_stages);
    return ((add_stages + (2 * mul_stages)) + 3);
  endfunction

  // Thread tags (rays or packets in flight) a tag of tag_bits bits can name.
  function automatic int unsigned tag_count(input int unsigned tag_bits);
    return (1 << tag_bits);
  endfunction

  // ---- values the RTL reads (config/trisect.toml, used_by = ["rtl", ...]) ----
  localparam int unsigned FpExpBits = 8;
  localparam int unsigned FpManBits = 23;
  localparam int unsigned FpCanonicalNan = 2143289344;
  localparam int unsigned RecIndexBits = 7;
  localparam int unsigned RecC0FracBits = 28;
  localparam int unsigned RecC1FracBits = 19;
  localparam int unsigned RecC2FracBits = 12;
  localparam int unsigned RecSqDropBits = 14;
  localparam int unsigned IuFold = 2;
  localparam bit IuCull = 1'b1;
  localparam int unsigned IuAddStages = 2;
  localparam int unsigned IuMulStages = 2;
  localparam int unsigned IuRecStages = 3;
  localparam int unsigned IuCmpStages = 0;
  localparam int unsigned IuTagBits = 6;
  localparam int unsigned IuTags = tag_count(IuTagBits);
  localparam int unsigned TraversalLatency = tu_latency(IuAddStages, IuMulStages);

  // Reciprocal table, one entry per segment: value = entry / 2^28.
  localparam logic [127:0][27:0] RecC0 = 3584'h804020180c121b814327e81c635c824a4e682cf7508355ace83dcf9584655da84eedd385797b986053c3869222b872032b87af6fd883fddf88d180d89645c589f87478a8dcd28b246a88bbc50d8c558428cf008d8d8be348e2917e8ec7ab48f67a1e900900990abcc0915009191f5bcc929cebf93459be93efd1c949b92e9548e4995f7cc796a8501975a751980e41598c3bac997ae779a33cd69aee7309baade99c6916a9d2921c9deb06d9eaecc99f747a1a03c169a105a93a1d1398a29ecf1a36e71aa440291a513fd7a5e9f6fa6c21dfa79c7b1a879171a957fabaa392f3ab1cbddac02b01aceb0f9add5e63aec33e2afb321ab0a59b4b19ab5cb2927c3b38cf9bb48a39db58a485b68d313b79300bb89bc37b9a7863bab6561bbc8409bcdd536bdf59c9bf112a9c0300c0c152501c278061c3a13dec4ce07bc5fe740c73293dc86a789c9a6340cae5d86cc29787cd71275cebcf8cd00d00dd161544d2ba084d417329d578e98d6df440d84a599d9ba425db2f172dca8f16de27eb3dfac1f7e135a9de2c4a69e45932de5f36cbe79372ee939652eae5640ec97912ee500eef00f00ff1d48bdf3a0d53f57403df74e3fcf92fb22fb18856fd08e55ff00ff0;

  // Reciprocal table, one entry per segment: value = entry / 2^19.
  localparam logic [127:0][18:0] RecC1 = 2432'h4040481839051320e4b424f885aed0d8321f5f4478c8a0e9165e2314c46bd48ea611faa2441f491f493795296fa57e94ba0a988c133b6a6cbb4e4369de353e88a82a8510a2a383949ef299c253f76a972155f52b222570deafb4d62a6acbdf5a50eb65217010ae7135dc3cbd50d7e41303dc616a2c4b898d47b225965482cc91d9d35b42af69624d4e59ae1db65036dbd8ddbe5c01538980725f6e7275d3333b056774e0f12cde790bd9ba7c900fbdd1fd4ac05e7822d10747214814351c882d9137c62d57c67a58e9ab2090647f549dd1957f12e9866486cd7fd9ce693dace833e51691a4de74de96a454d5a01ad75d5f6cec809da2d0b6bd9725aaeea6df196c0c9586daf187de46fecbaf19d1af45edea3ccd7883b54fb7764708e1e471fcfb5bad5d77741f28dfec927e86aff018;

  // Reciprocal table, one entry per segment: value = entry / 2^12.
  localparam logic [127:0][11:0] RecC2 = 1536'h20320920f21621c22222923023723e24524c25325a26226a27127928128929229a2a32ab2b42bd2c72d02da2e32ed2f730130c31632132c33734334e35a36637337f38c3993a63b43c13d03de3ec3fb40a41a42a43a44a45b46c47e48f4a24b44c74db4ee50251752c54255856e58559d5b55cd5e660061a63565166d6896a76c56e470472474576778a7ad7d27f781e84586d8978c18ed9199479769a69d8a0ba3fa75aacae5b1fb5bb99bd8c19c5cca1ce8d31d7ddcae1ae6dec2f19f73fd0;

endpackage
