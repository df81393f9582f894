// The product ray caster: one Embree 3 scene per mesh. This is the only translation unit of the
// library that includes Embree.
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include "raycast/caster_common.hpp"
#include "raycast/embree_baseline.hpp"
#include "sightline/core/error.hpp"
#include "sightline/raycast/ray_caster.hpp"

namespace sightline {
namespace {

using raycast_detail::EmbreeStrategy;

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unknown error";
}

/// Flush-to-zero and denormals-are-zero for the calling thread while tracing (Embree's advice),
/// restoring the caller's MXCSR afterwards.
class FtzDazScope {
 public:
  FtzDazScope() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FtzDazScope() { _mm_setcsr(saved_); }
  FtzDazScope(const FtzDazScope&) = delete;
  FtzDazScope& operator=(const FtzDazScope&) = delete;

 private:
  unsigned saved_;
};

// 10-bit spread for a 30-bit Morton code.
constexpr std::uint32_t spread_bits(std::uint32_t x) {
  x &= 0x3ffu;
  x = (x | (x << 16)) & 0x030000ffu;
  x = (x | (x << 8)) & 0x0300f00fu;
  x = (x | (x << 4)) & 0x030c30c3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

// spread_bits of every 10-bit value, looked up instead of computed per coordinate.
constexpr std::array<std::uint32_t, 1024> kSpread = [] {
  std::array<std::uint32_t, 1024> t{};
  for (std::uint32_t x = 0; x < 1024; ++x) t[x] = spread_bits(x);
  return t;
}();

constexpr std::size_t kSortThreshold = 64;  // below this a batch is traced in the given order

// Sorts `items` (packed key << 32 | index) by key, stably: a least-significant-digit radix sort
// on kDigit-bit digits, every digit's histogram counted in one read of the items, then a scatter
// per digit some key uses (`used`: the OR of the keys).
template <int kDigit>
void radix_sort_keys(std::vector<std::uint64_t>& items, std::uint32_t used) {
  constexpr int kMaxPasses = (32 + kDigit - 1) / kDigit;
  constexpr std::uint64_t kMask = (1u << kDigit) - 1;
  int passes = 0;
  while (passes < kMaxPasses && (used >> (passes * kDigit)) != 0) ++passes;
  std::array<std::array<std::uint32_t, kMask + 1>, kMaxPasses> start{};
  for (const std::uint64_t x : items) {
    for (int p = 0; p < passes; ++p) ++start[p][(x >> (32 + p * kDigit)) & kMask];
  }
  std::vector<std::uint64_t> next(items.size());
  for (int p = 0; p < passes; ++p) {
    std::uint32_t sum = 0;
    for (std::uint32_t& c : start[p]) sum += std::exchange(c, sum);
    const int shift = 32 + p * kDigit;
    for (const std::uint64_t x : items) next[start[p][(x >> shift) & kMask]++] = x;
    items.swap(next);
  }
}

// Indices 0..n-1 ordered by key_of(i), ties by ascending index (the order std::sort gives the
// pairs (key, index)). The items are packed, so the passes read them in sequence instead of
// gathering keys by index.
template <class KeyOf>  // std::uint32_t key_of(std::size_t i)
std::vector<std::uint32_t> order_by_key(std::size_t n, KeyOf&& key_of) {
  std::vector<std::uint64_t> items(n);
  std::uint32_t used = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t key = key_of(i);
    items[i] = std::uint64_t{key} << 32 | i;
    used |= key;
  }
  // A stable sort gives the same order whatever the digit width: small batches take 8-bit
  // digits (a pass more, but histograms of 256 counts instead of 2048 to clear and sum).
  if (n < 8192) {
    radix_sort_keys<8>(items, used);
  } else {
    radix_sort_keys<11>(items, used);
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(items[i]);
  return order;
}

class EmbreeCaster final : public RayCaster {
 public:
  EmbreeCaster(const TriangleMesh& mesh, const RayCasterOptions& options, EmbreeStrategy strategy)
      : tolerance_(raycast_detail::resolve_end_tolerance(mesh, options, "embree")),
        strategy_(strategy),
        center_(mesh.bounds().center()) {
    device_ = rtcNewDevice("verbose=0");
    if (device_ == nullptr) {
      throw Error(std::string("embree ray caster: cannot create a device: ") +
                  error_name(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(device_, &EmbreeCaster::on_error, this);
    try {
      build(mesh);
    } catch (...) {
      release();
      throw;
    }
  }

  ~EmbreeCaster() override { release(); }
  EmbreeCaster(const EmbreeCaster&) = delete;
  EmbreeCaster& operator=(const EmbreeCaster&) = delete;

  void occluded(const Vec3& origin, std::span<const Vec3> targets,
                std::span<std::uint8_t> hidden) const override {
    raycast_detail::check_sizes("embree", targets.size(), hidden.size(), "targets", "hidden flags");
    if (targets.empty()) return;
    const FtzDazScope ftz;
    const bool sorted = strategy_ == EmbreeStrategy::kPacket16Sorted ||
                        strategy_ == EmbreeStrategy::kPacket16DirSorted;
    if (sorted && targets.size() >= kSortThreshold) {
      const std::vector<std::uint32_t> order = strategy_ == EmbreeStrategy::kPacket16Sorted
                                                   ? morton_order(targets)
                                                   : direction_order(origin, targets);
      trace(
          targets.size(),
          [&](std::size_t k) -> const Vec3& {
            (void)k;
            return origin;
          },
          [&](std::size_t k) -> const Vec3& { return targets[order[k]]; },
          [&](std::size_t k, std::uint8_t h) { hidden[order[k]] = h; });
    } else {
      trace(
          targets.size(), [&](std::size_t) -> const Vec3& { return origin; },
          [&](std::size_t k) -> const Vec3& { return targets[k]; },
          [&](std::size_t k, std::uint8_t h) { hidden[k] = h; });
    }
    check_error();
  }

  void occluded_scattered(const Vec3& origin, std::span<const Vec3> targets,
                          std::span<std::uint8_t> hidden) const override {
    raycast_detail::check_sizes("embree", targets.size(), hidden.size(), "targets", "hidden flags");
    if (targets.empty()) return;
    const FtzDazScope ftz;
    RTCIntersectContext context;  // incoherent: single rays
    rtcInitIntersectContext(&context);
    trace_single(
        targets.size(), [&](std::size_t) -> const Vec3& { return origin; },
        [&](std::size_t k) -> const Vec3& { return targets[k]; },
        [&](std::size_t k, std::uint8_t h) { hidden[k] = h; }, context);
    check_error();
  }

  void occluded(std::span<const Vec3> origins, std::span<const Vec3> targets,
                std::span<std::uint8_t> hidden) const override {
    raycast_detail::check_sizes("embree", origins.size(), targets.size(), "origins", "targets");
    raycast_detail::check_sizes("embree", targets.size(), hidden.size(), "targets", "hidden flags");
    if (targets.empty()) return;
    const FtzDazScope ftz;
    trace(
        targets.size(), [&](std::size_t k) -> const Vec3& { return origins[k]; },
        [&](std::size_t k) -> const Vec3& { return targets[k]; },
        [&](std::size_t k, std::uint8_t h) { hidden[k] = h; });
    check_error();
  }

  void intersect(std::span<const Vec3> origins, std::span<const Vec3> directions,
                 std::span<RayHit> hits, double t_max) const override {
    raycast_detail::check_sizes("embree", origins.size(), directions.size(), "origins",
                                "directions");
    raycast_detail::check_sizes("embree", directions.size(), hits.size(), "directions", "hits");
    if (hits.empty()) return;
    const FtzDazScope ftz;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const float tfar =
        std::isfinite(t_max) ? static_cast<float>(t_max) : std::numeric_limits<float>::infinity();
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[16];
    const std::size_t n = hits.size();
    for (std::size_t base = 0; base < n; base += 16) {
      const std::size_t count = std::min<std::size_t>(16, n - base);
      for (std::size_t lane = 0; lane < 16; ++lane) {
        const bool live = lane < count;
        valid[lane] = live ? -1 : 0;
        const Vec3 o = live ? Vec3(origins[base + lane] - center_) : Vec3::Zero();
        const Vec3 d = live ? directions[base + lane] : Vec3::UnitX();
        packet.ray.org_x[lane] = static_cast<float>(o.x());
        packet.ray.org_y[lane] = static_cast<float>(o.y());
        packet.ray.org_z[lane] = static_cast<float>(o.z());
        packet.ray.dir_x[lane] = static_cast<float>(d.x());
        packet.ray.dir_y[lane] = static_cast<float>(d.y());
        packet.ray.dir_z[lane] = static_cast<float>(d.z());
        packet.ray.tnear[lane] = 0.0f;
        packet.ray.tfar[lane] = live ? tfar : 0.0f;
        packet.ray.time[lane] = 0.0f;
        packet.ray.mask[lane] = 0xffffffffu;
        packet.ray.id[lane] = 0;
        packet.ray.flags[lane] = 0;
        packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene_, &context, &packet);
      for (std::size_t lane = 0; lane < count; ++lane) {
        RayHit h;
        if (packet.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID) {
          h.t = packet.ray.tfar[lane];
          h.triangle = packet.hit.primID[lane];
        }
        hits[base + lane] = h;
      }
    }
    check_error();
  }

  [[nodiscard]] double end_tolerance() const override { return tolerance_; }
  [[nodiscard]] std::string name() const override { return "embree"; }

 private:
  static void on_error(void* self, RTCError code, const char* message) {
    auto* caster = static_cast<EmbreeCaster*>(self);
    const std::lock_guard<std::mutex> lock(caster->message_mutex_);
    if (caster->last_message_.empty()) {
      caster->last_message_ =
          std::string(error_name(code)) + (message ? std::string(": ") + message : std::string());
    }
  }

  void check_error() const {
    const RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE) return;
    std::string message;
    {
      const std::lock_guard<std::mutex> lock(message_mutex_);
      message = last_message_;
    }
    throw Error("embree ray caster: " +
                (message.empty() ? std::string(error_name(code)) : message));
  }

  void build(const TriangleMesh& mesh) {
    scene_ = rtcNewScene(device_);
    check_error();
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    if (mesh.num_triangles() > 0) {
      if (mesh.num_vertices() > std::numeric_limits<std::uint32_t>::max()) {
        throw Error("embree ray caster: too many vertices for 32-bit indices");
      }
      RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      check_error();
      rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_HIGH);
      // Float vertices relative to the bounding-box centre: the rounding error then scales with
      // the part size, not with its distance from the world origin.
      auto* vertices = static_cast<float*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                  3 * sizeof(float), mesh.num_vertices()));
      auto* indices = static_cast<std::uint32_t*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(std::uint32_t), mesh.num_triangles()));
      if (vertices == nullptr || indices == nullptr) {
        rtcReleaseGeometry(geometry);
        check_error();
        throw Error("embree ray caster: cannot allocate the geometry buffers");
      }
      for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
        const Vec3 p = mesh.vertices[v] - center_;
        for (int c = 0; c < 3; ++c) vertices[3 * v + c] = static_cast<float>(p[c]);
      }
      for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
        for (int c = 0; c < 3; ++c) indices[3 * t + c] = mesh.triangles[t][c];
      }
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene_, geometry);
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(scene_);
    check_error();
  }

  void release() {
    if (scene_ != nullptr) rtcReleaseScene(scene_);
    if (device_ != nullptr) rtcReleaseDevice(device_);
    scene_ = nullptr;
    device_ = nullptr;
  }

  // Indices of the targets along a Morton curve over their bounding box: neighbouring rays of one
  // origin then share BVH nodes, which keeps the 16-ray packets coherent.
  static std::vector<std::uint32_t> morton_order(std::span<const Vec3> targets) {
    BoundingBox box;
    for (const Vec3& p : targets) box.extend(p);
    const Vec3 size = box.size();
    Vec3 scale;
    for (int c = 0; c < 3; ++c) scale[c] = size[c] > 0.0 ? 1023.0 / size[c] : 0.0;
    return order_by_key(targets.size(), [&](std::size_t i) {
      const Vec3 q = (targets[i] - box.min).cwiseProduct(scale);
      return kSpread[static_cast<std::uint32_t>(q[0]) & 0x3ffu] |
             (kSpread[static_cast<std::uint32_t>(q[1]) & 0x3ffu] << 1) |
             (kSpread[static_cast<std::uint32_t>(q[2]) & 0x3ffu] << 2);
    });
  }

  // Indices of the targets ordered by the direction from `origin`: a 2-D Morton curve over the
  // octahedral map of the unit sphere (16 bits per coordinate over the batch's extent).
  static std::vector<std::uint32_t> direction_order(const Vec3& origin,
                                                    std::span<const Vec3> targets) {
    std::vector<std::array<double, 2>> uv(targets.size());
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const Vec3 d = targets[i] - origin;
      const double l1 = std::abs(d.x()) + std::abs(d.y()) + std::abs(d.z());
      double x = l1 > 0 ? d.x() / l1 : 0.0, y = l1 > 0 ? d.y() / l1 : 0.0;
      if (d.z() < 0) {
        const double fx = (1.0 - std::abs(y)) * (x >= 0 ? 1.0 : -1.0);
        const double fy = (1.0 - std::abs(x)) * (y >= 0 ? 1.0 : -1.0);
        x = fx;
        y = fy;
      }
      uv[i] = {x, y};
      for (int c = 0; c < 2; ++c) {
        lo[c] = std::min(lo[c], uv[i][c]);
        hi[c] = std::max(hi[c], uv[i][c]);
      }
    }
    double scale[2];
    for (int c = 0; c < 2; ++c) scale[c] = hi[c] > lo[c] ? 65535.0 / (hi[c] - lo[c]) : 0.0;
    auto spread16 = [](std::uint64_t x) {
      x &= 0xffffu;
      x = (x | (x << 8)) & 0x00ff00ffu;
      x = (x | (x << 4)) & 0x0f0f0f0fu;
      x = (x | (x << 2)) & 0x33333333u;
      x = (x | (x << 1)) & 0x55555555u;
      return x;
    };
    return order_by_key(targets.size(), [&](std::size_t i) {
      const auto qx = static_cast<std::uint64_t>((uv[i][0] - lo[0]) * scale[0]);
      const auto qy = static_cast<std::uint64_t>((uv[i][1] - lo[1]) * scale[1]);
      return static_cast<std::uint32_t>(spread16(qx) | (spread16(qy) << 1));
    });
  }

  // Float ray of the segment k: origin relative to the scene centre, unit direction, tfar in
  // metres = |target - origin| - tolerance. False when nothing of the segment is left.
  struct FloatRay {
    float o[3], d[3], tfar;
  };
  bool make_ray(const Vec3& origin, const Vec3& target, FloatRay& ray) const {
    const Vec3 delta = target - origin;
    const double length = delta.norm();
    const double tfar = length - tolerance_;
    if (!(tfar > 0.0)) return false;
    const Vec3 o = origin - center_;
    const Vec3 d = delta / length;
    for (int c = 0; c < 3; ++c) {
      ray.o[c] = static_cast<float>(o[c]);
      ray.d[c] = static_cast<float>(d[c]);
    }
    ray.tfar = static_cast<float>(tfar);
    return true;
  }

  template <typename Origin, typename Target, typename Store>
  void trace(std::size_t n, Origin origin_of, Target target_of, Store store) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    switch (strategy_) {
      case EmbreeStrategy::kPacket16Sorted:
      case EmbreeStrategy::kPacket16DirSorted:
      case EmbreeStrategy::kPacket16:
        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        trace_packets(n, origin_of, target_of, store, context);
        return;
      case EmbreeStrategy::kStream1M:
        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        trace_stream(n, origin_of, target_of, store, context);
        return;
      case EmbreeStrategy::kSingle:
        trace_single(n, origin_of, target_of, store, context);
        return;
    }
  }

  template <typename Origin, typename Target, typename Store>
  void trace_packets(std::size_t n, Origin origin_of, Target target_of, Store store,
                     RTCIntersectContext& context) const {
    alignas(64) RTCRay16 packet;
    alignas(64) int valid[16];
    // The fields Embree only reads and every ray shares, once (occluded() writes only tfar).
    for (std::size_t lane = 0; lane < 16; ++lane) {
      packet.tnear[lane] = 0.0f;
      packet.time[lane] = 0.0f;
      packet.mask[lane] = 0xffffffffu;
      packet.id[lane] = 0;
      packet.flags[lane] = 0;
    }
    for (std::size_t base = 0; base < n; base += 16) {
      const std::size_t count = std::min<std::size_t>(16, n - base);
      bool any = false;
      for (std::size_t lane = 0; lane < 16; ++lane) {
        FloatRay ray{};
        const bool live =
            lane < count && make_ray(origin_of(base + lane), target_of(base + lane), ray);
        valid[lane] = live ? -1 : 0;
        any = any || live;
        packet.org_x[lane] = ray.o[0];
        packet.org_y[lane] = ray.o[1];
        packet.org_z[lane] = ray.o[2];
        packet.dir_x[lane] = live ? ray.d[0] : 1.0f;
        packet.dir_y[lane] = ray.d[1];
        packet.dir_z[lane] = ray.d[2];
        packet.tfar[lane] = live ? ray.tfar : 0.0f;
      }
      if (any) rtcOccluded16(valid, scene_, &context, &packet);
      for (std::size_t lane = 0; lane < count; ++lane) {
        // Embree sets tfar to -inf for an occluded ray.
        store(base + lane, static_cast<std::uint8_t>(valid[lane] != 0 && packet.tfar[lane] < 0.0f));
      }
    }
  }

  template <typename Origin, typename Target, typename Store>
  void trace_stream(std::size_t n, Origin origin_of, Target target_of, Store store,
                    RTCIntersectContext& context) const {
    constexpr std::size_t kChunk = 4096;
    std::vector<RTCRay> rays(std::min(n, kChunk));
    std::vector<std::uint8_t> live(rays.size());
    for (std::size_t base = 0; base < n; base += kChunk) {
      const std::size_t count = std::min(kChunk, n - base);
      for (std::size_t k = 0; k < count; ++k) {
        FloatRay ray{};
        live[k] = make_ray(origin_of(base + k), target_of(base + k), ray);
        fill(rays[k], ray, live[k] != 0);
      }
      rtcOccluded1M(scene_, &context, rays.data(), static_cast<unsigned>(count), sizeof(RTCRay));
      for (std::size_t k = 0; k < count; ++k) {
        store(base + k, static_cast<std::uint8_t>(live[k] != 0 && rays[k].tfar < 0.0f));
      }
    }
  }

  template <typename Origin, typename Target, typename Store>
  void trace_single(std::size_t n, Origin origin_of, Target target_of, Store store,
                    RTCIntersectContext& context) const {
    for (std::size_t k = 0; k < n; ++k) {
      FloatRay ray{};
      if (!make_ray(origin_of(k), target_of(k), ray)) {
        store(k, 0);
        continue;
      }
      RTCRay r;
      fill(r, ray, true);
      rtcOccluded1(scene_, &context, &r);
      store(k, static_cast<std::uint8_t>(r.tfar < 0.0f));
    }
  }

  // A dead ray gets tnear > tfar, which Embree skips.
  static void fill(RTCRay& r, const FloatRay& ray, bool live) {
    r.org_x = ray.o[0];
    r.org_y = ray.o[1];
    r.org_z = ray.o[2];
    r.dir_x = live ? ray.d[0] : 1.0f;
    r.dir_y = ray.d[1];
    r.dir_z = ray.d[2];
    r.tnear = live ? 0.0f : 1.0f;
    r.tfar = live ? ray.tfar : 0.0f;
    r.time = 0.0f;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
  }

  double tolerance_;
  EmbreeStrategy strategy_;
  Vec3 center_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  mutable std::mutex message_mutex_;
  std::string last_message_;
};

}  // namespace

std::unique_ptr<RayCaster> make_embree_caster(const TriangleMesh& mesh,
                                              const RayCasterOptions& options) {
  return std::make_unique<EmbreeCaster>(mesh, options, EmbreeStrategy::kPacket16Sorted);
}

namespace raycast_detail {
std::unique_ptr<RayCaster> make_embree_caster(const TriangleMesh& mesh,
                                              const RayCasterOptions& options,
                                              EmbreeStrategy strategy) {
  return std::make_unique<EmbreeCaster>(mesh, options, strategy);
}
}  // namespace raycast_detail

}  // namespace sightline
