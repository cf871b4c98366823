// trisect._core.CoreScene: BVH build, ray queries and camera rendering (docs/bvh.md).
//
// Arrays are accepted untyped and checked here, so a wrong dtype, shape or layout is a
// ValueError naming the argument (the Python wrapper trisect.Scene converts before calling).
// The GIL is released while building and tracing. Tracing runs on worker threads while the
// calling thread wakes every kPollMs to check for signals (Ctrl-C stops the workers and raises
// KeyboardInterrupt) and to call the progress callback.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "bindings.hpp"
#include "bvh/bvh.hpp"
#include "render/camera.hpp"
#include "render/render.hpp"

namespace nb = nanobind;
using namespace trisect;

namespace {

using AnyArray = nb::ndarray<nb::ro, nb::device::cpu>;

template <class T>
const char* dtype_name() {
  if constexpr (std::is_same_v<T, float>) return "float32";
  else return "uint32";
}

// Checks dtype, shape (cols = 0: 1-D) and C-contiguity; returns the number of rows.
template <class T>
std::size_t check_array(const AnyArray& a, const char* name, std::size_t cols) {
  const std::string nm(name);
  if (a.dtype() != nb::dtype<T>())
    throw std::invalid_argument(nm + ": expected dtype " + dtype_name<T>());
  const std::size_t want_ndim = cols ? 2 : 1;
  if (a.ndim() != want_ndim)
    throw std::invalid_argument(nm + ": expected " + std::to_string(want_ndim) + "-D array, got " +
                                std::to_string(a.ndim()) + "-D");
  if (cols && a.shape(1) != cols)
    throw std::invalid_argument(nm + ": expected shape (n, " + std::to_string(cols) + "), got (" +
                                std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + ")");
  // Strides of an empty array, or of the row axis of a single row, do not matter.
  const bool contiguous = a.shape(0) == 0 ||
                          (cols ? ((a.shape(0) == 1 || a.stride(0) == std::int64_t(cols)) && a.stride(1) == 1)
                                : (a.shape(0) == 1 || a.stride(0) == 1));
  if (!contiguous) throw std::invalid_argument(nm + ": array must be C-contiguous");
  return a.shape(0);
}

// Per-ray outputs in numpy-ready storage (bits written as uint32, exposed as float32).
struct Outputs {
  OwnedArray<bool, std::uint8_t> hit;
  OwnedArray<float, std::uint32_t> t, u, v;
  OwnedArray<std::int64_t> tri_id;
  explicit Outputs(std::size_t n) : hit(n), t(n), u(n), v(n), tri_id(n) {}
  render::HitBuffers buffers() { return {hit.data, t.data, u.data, v.data, tri_id.data}; }
  nb::dict to_dict(std::initializer_list<std::size_t> shape, const render::FrameStats& st) {
    nb::dict d;
    d["hit"] = hit.to_numpy(shape);
    d["t"] = t.to_numpy(shape);
    d["u"] = u.to_numpy(shape);
    d["v"] = v.to_numpy(shape);
    d["triangle_id"] = tri_id.to_numpy(shape);
    nb::dict s;
    s["rays"] = st.rays;
    s["hits"] = st.hits;
    s["node_steps"] = st.node_steps;
    s["tri_tests"] = st.tri_tests;
    s["cull_tests"] = st.cull_tests;
    s["max_stack_depth"] = st.max_stack;
    d["stats"] = s;
    return d;
  }
};

// How often the calling thread checks for Ctrl-C and reports progress while workers trace.
constexpr auto kPollMs = std::chrono::milliseconds(50);

// Runs job() (pure C++, no Python) on a worker thread. Meanwhile the calling thread, which
// holds the GIL, checks for signals and calls poll() every kPollMs. A pending signal (Ctrl-C)
// or an exception from poll() sets `cancel`, waits for the worker (which stops after its
// current work item) and raises; an exception from job() is rethrown here.
template <class Job, class Poll>
void run_interruptible(const Job& job, std::atomic<bool>& cancel, const Poll& poll) {
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;
  std::exception_ptr job_error;
  std::thread worker([&] {
    try {
      job();
    } catch (...) {
      job_error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(m);
      finished = true;
    }
    cv.notify_one();
  });
  auto stop_and_join = [&] {
    cancel.store(true);
    nb::gil_scoped_release release;
    worker.join();
  };
  for (;;) {
    bool done;
    {
      nb::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(m);
      done = cv.wait_for(lock, kPollMs, [&] { return finished; });
    }
    if (done) break;
    if (PyErr_CheckSignals() != 0) {
      stop_and_join();
      throw nb::python_error();
    }
    try {
      poll();
    } catch (...) {
      stop_and_join();
      throw;
    }
  }
  {
    nb::gil_scoped_release release;
    worker.join();
  }
  if (job_error) std::rethrow_exception(job_error);
}

unsigned check_threads(long threads) {
  if (threads < 0 || threads > 4096) throw std::invalid_argument("threads must be in [0, 4096] (0 = all cores)");
  return unsigned(threads);
}

class CoreScene {
 public:
  CoreScene(const AnyArray& vertices, const AnyArray& faces, long max_leaf_size, long sah_bins) {
    const std::size_t nv = check_array<float>(vertices, "vertices", 3);
    const std::size_t nf = check_array<std::uint32_t>(faces, "faces", 3);
    if (max_leaf_size < 1 || max_leaf_size > long(bvh::kMaxLeafCount))
      throw std::invalid_argument("max_leaf_size must be in [1, 15], got " + std::to_string(max_leaf_size));
    if (sah_bins < 2 || sah_bins > 1024)
      throw std::invalid_argument("sah_bins must be in [2, 1024], got " + std::to_string(sah_bins));
    std::vector<fp::bits> v(3 * nv);
    std::vector<std::uint32_t> f(3 * nf);
    if (nv) std::memcpy(v.data(), vertices.data(), v.size() * 4);
    if (nf) std::memcpy(f.data(), faces.data(), f.size() * 4);
    params_.max_leaf_size = std::uint32_t(max_leaf_size);
    params_.sah_bins = std::uint32_t(sah_bins);
    std::atomic<bool> cancel{false};
    params_.cancel = &cancel;
    run_interruptible(
        [&] {
          const auto start = std::chrono::steady_clock::now();
          bvh_ = bvh::build(v, f, params_);
          build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          sah_cost_ = bvh::sah_cost(bvh_, params_);
        },
        cancel, [] {});
    params_.cancel = nullptr;
  }

  std::size_t num_vertices() const { return bvh_.vertices.size() / 3; }
  std::size_t num_triangles() const { return bvh_.tri_id.size(); }
  std::size_t num_nodes() const { return bvh_.nodes.size(); }
  std::uint32_t depth() const { return bvh_.depth; }
  double build_seconds() const { return build_seconds_; }
  double sah_cost() const { return sah_cost_; }
  std::uint32_t max_leaf_size() const { return params_.max_leaf_size; }
  std::uint32_t sah_bins() const { return params_.sah_bins; }

  nb::tuple bounds() const {
    OwnedArray<float, std::uint32_t> lo(3), hi(3);
    for (int i = 0; i < 3; ++i) {
      lo.data[i] = bvh_.bounds.lo[i];
      hi.data[i] = bvh_.bounds.hi[i];
    }
    return nb::make_tuple(lo.to_numpy({3}), hi.to_numpy({3}));
  }

  nb::dict intersect(const AnyArray& origins, const AnyArray& directions, const AnyArray& tmin,
                     const AnyArray& tmax, long threads) {
    const std::size_t n = check_array<float>(origins, "origins", 3);
    if (check_array<float>(directions, "directions", 3) != n)
      throw std::invalid_argument("directions must have as many rows as origins");
    if (check_array<float>(tmin, "tmin", 0) != n) throw std::invalid_argument("tmin must have one value per ray");
    if (check_array<float>(tmax, "tmax", 0) != n) throw std::invalid_argument("tmax must have one value per ray");
    render::TraceOptions opt;
    opt.threads = check_threads(threads);
    std::vector<model::Ray> rays(n);
    const auto* o = static_cast<const fp::bits*>(origins.data());
    const auto* d = static_cast<const fp::bits*>(directions.data());
    const auto* lo = static_cast<const fp::bits*>(tmin.data());
    const auto* hi = static_cast<const fp::bits*>(tmax.data());
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        rays[i].o[k] = o[3 * i + k];
        rays[i].d[k] = d[3 * i + k];
      }
      rays[i].tmin = lo[i];
      rays[i].tmax = hi[i];
    }
    Outputs out(n);
    render::FrameStats st;
    std::atomic<bool> cancel{false};
    opt.cancel = &cancel;
    const render::HitBuffers buffers = out.buffers();
    run_interruptible([&] { st = render::trace_rays(bvh_, rays.data(), n, buffers, opt); }, cancel, [] {});
    return out.to_dict({n}, st);
  }

  nb::dict render(const std::array<double, 3>& eye, const std::array<double, 3>& target,
                  const std::array<double, 3>& up, double vfov_deg, long width, long height, long threads,
                  bool reference, nb::object progress, bool packet) {
    if (width < 1 || height < 1 || width > 65536 || height > 65536)
      throw std::invalid_argument("image width and height must be in [1, 65536], got " + std::to_string(width) +
                                  "x" + std::to_string(height));
    if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
      throw std::invalid_argument("progress must be a callable or None");
    const render::Camera cam(eye, target, up, vfov_deg, std::uint32_t(width), std::uint32_t(height));
    render::TraceOptions opt;
    opt.threads = check_threads(threads);
    opt.reference = reference;
    opt.packet = packet;
    const std::uint32_t h = std::uint32_t(height), w = std::uint32_t(width);
    Outputs out(std::size_t(w) * h);
    render::FrameStats total;
    std::atomic<bool> cancel{false};
    std::atomic<std::size_t> tiles_done{0};
    opt.cancel = &cancel;
    opt.items_done = &tiles_done;
    const render::HitBuffers buffers = out.buffers();
    // Tiles are taken in row-major order, so finished tiles / tiles per row approximates the
    // rows done (for the progress callback only).
    const std::size_t tiles_x = render::tile_count(w, 0, std::min<std::uint32_t>(h, cfg::kRenderTile));
    auto report = [&] {
      if (progress.is_none()) return;
      const std::size_t rows = tiles_done.load() / tiles_x * cfg::kRenderTile;
      progress(std::uint32_t(std::min<std::size_t>(rows, h)), h);
    };
    run_interruptible([&] { total = render::render_rows(bvh_, cam, 0, h, buffers, opt); }, cancel, report);
    if (!progress.is_none()) progress(h, h);
    return out.to_dict({std::size_t(h), std::size_t(width)}, total);
  }

  nb::dict memory_image() const {
    nb::dict d;
    d["nodes"] = nb::bytes(reinterpret_cast<const char*>(bvh_.nodes.data()), bvh_.nodes.size() * sizeof(bvh::Node));
    d["tri_indices"] = nb::bytes(reinterpret_cast<const char*>(bvh_.tri_indices.data()), bvh_.tri_indices.size() * 4);
    d["vertices"] = nb::bytes(reinterpret_cast<const char*>(bvh_.vertices.data()), bvh_.vertices.size() * 4);
    OwnedArray<std::uint32_t> id(bvh_.tri_id.size());
    std::copy(bvh_.tri_id.begin(), bvh_.tri_id.end(), id.data);
    d["tri_id"] = id.to_numpy({bvh_.tri_id.size()});
    return d;
  }

  const bvh::Bvh& bvh() const { return bvh_; }

 private:
  bvh::BuildParams params_;
  bvh::Bvh bvh_;
  double build_seconds_ = 0.0;
  double sah_cost_ = 0.0;
};

// The camera's binary32 frame vectors and the directions of every pixel (row-major), as bits:
// what the ray generator is programmed with and what it must produce (tests compare
// trisect.Camera's numpy arithmetic with these).
nb::dict camera_rays(const std::array<double, 3>& eye, const std::array<double, 3>& target,
                     const std::array<double, 3>& up, double vfov_deg, long width, long height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw std::invalid_argument("image width and height must be in [1, 16384], got " + std::to_string(width) +
                                "x" + std::to_string(height));
  const render::Camera cam(eye, target, up, vfov_deg, std::uint32_t(width), std::uint32_t(height));
  const render::RayFrame& f = cam.frame();
  nb::dict d;
  for (const auto& [name, v] : {std::pair<const char*, const model::Vec3*>{"origin", &f.origin},
                                {"dir00", &f.dir00}, {"dx", &f.dx}, {"dy", &f.dy}}) {
    OwnedArray<std::uint32_t> a(3);
    for (int i = 0; i < 3; ++i) a.data[i] = (*v)[i];
    d[name] = a.to_numpy({3});
  }
  const std::size_t n = std::size_t(width) * std::size_t(height);
  OwnedArray<std::uint32_t> dirs(3 * n);
  for (std::uint32_t y = 0; y < std::uint32_t(height); ++y)
    for (std::uint32_t x = 0; x < std::uint32_t(width); ++x) {
      const model::Ray r = cam.ray(x, y);
      for (int i = 0; i < 3; ++i) dirs.data[3 * (std::size_t(y) * std::size_t(width) + x) + i] = r.d[i];
    }
  d["directions"] = dirs.to_numpy({n, 3});
  return d;
}

}  // namespace

void bind_scene(nb::module_& m) {
  m.def("camera_rays", &camera_rays, nb::arg("eye"), nb::arg("target"), nb::arg("up"), nb::arg("vfov_deg"),
        nb::arg("width"), nb::arg("height"),
        "The camera's binary32 frame vectors (origin, dir00, dx, dy: uint32 (3,)) and the directions of "
        "every pixel (directions: uint32 (width*height, 3), row-major), as bits (docs/scenes.md).");
  nb::class_<CoreScene>(m, "CoreScene",
                        "Mesh + SAH BVH in the hardware's memory layout, traced with the bit-accurate "
                        "arithmetic. vertices: float32 (n, 3), faces: uint32 (m, 3), both C-contiguous.")
      .def(nb::init<const AnyArray&, const AnyArray&, long, long>(), nb::arg("vertices"), nb::arg("faces"),
           nb::arg("max_leaf_size") = long(cfg::kBvhMaxLeafSize), nb::arg("sah_bins") = long(cfg::kBvhSahBins))
      .def_prop_ro("num_vertices", &CoreScene::num_vertices)
      .def_prop_ro("num_triangles", &CoreScene::num_triangles)
      .def_prop_ro("num_nodes", &CoreScene::num_nodes)
      .def_prop_ro("depth", &CoreScene::depth, "edges on the longest root-to-leaf path")
      .def_prop_ro("build_seconds", &CoreScene::build_seconds, "wall time of the BVH build")
      .def_prop_ro("sah_cost", &CoreScene::sah_cost, "SAH cost normalised to the scene box")
      .def_prop_ro("max_leaf_size", &CoreScene::max_leaf_size)
      .def_prop_ro("sah_bins", &CoreScene::sah_bins)
      .def_prop_ro("bounds", &CoreScene::bounds, "(lo, hi) float32 (3,) of all triangles' vertices")
      .def("intersect", &CoreScene::intersect, nb::arg("origins"), nb::arg("directions"), nb::arg("tmin"),
           nb::arg("tmax"), nb::arg("threads") = 0,
           "Closest hit of each ray (hit accepted for tmin <= t < tmax). Returns a dict: hit bool (n,), t, u, "
           "v float32 (n,), triangle_id int64 (n,) (-1 = miss; t = inf, u = v = 0), stats dict.")
      .def("render", &CoreScene::render, nb::arg("eye"), nb::arg("target"), nb::arg("up"), nb::arg("vfov_deg"),
           nb::arg("width"), nb::arg("height"), nb::arg("threads") = 0, nb::arg("reference") = false,
           nb::arg("progress") = nb::none(), nb::arg("packet") = false,
           "Primary rays of a pinhole camera (docs/bvh.md). Returns a dict of (height, width) arrays hit, t, u, "
           "v, triangle_id and stats. progress(done_rows, total_rows) is called on this thread while workers "
           "trace (every 50 ms, and once at the end); Ctrl-C stops the workers and raises KeyboardInterrupt. "
           "packet=True: "
           "tiles are packets culled against their frustum (same results; counts cull_tests).")
      .def("memory_image", &CoreScene::memory_image,
           "The arrays the hardware reads: nodes, tri_indices, vertices (bytes) and tri_id (uint32, original "
           "face index of each BVH-order triangle).");
}
