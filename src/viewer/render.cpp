// The renderer: primary rays through the RayCaster seam, Lambert shading with a head light, the
// nearest surface point's class colour, segments projected and rasterised over the picture.
#include "sightline/viewer/render.hpp"

#include <fmt/core.h>
#include <stb_easy_font.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/io/atomic_file.hpp"

namespace sightline::viewer {

PinholeCamera PinholeCamera::look_at(const Vec3& eye, const Vec3& target, const Vec3& up,
                                     double fov_y, int width, int height) {
  PinholeCamera c;
  c.eye = eye;
  const Vec3 f = (target - eye).normalized();
  Vec3 r = f.cross(up);
  if (r.norm() < 1e-9) r = f.cross(std::abs(f.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY());
  r.normalize();
  const Vec3 d = f.cross(r);
  c.rotation.col(0) = r;
  c.rotation.col(1) = d;
  c.rotation.col(2) = f;
  c.width = width;
  c.height = height;
  c.focal_px = 0.5 * height / std::tan(0.5 * fov_y);
  return c;
}

Vec3 PinholeCamera::project(const Vec3& p) const {
  const Vec3 q = rotation.transpose() * (p - eye);
  return Vec3(focal_px * q.x() / q.z() + 0.5 * width, focal_px * q.y() / q.z() + 0.5 * height,
              q.z());
}

namespace {

constexpr float kNoDepth = std::numeric_limits<float>::infinity();

// Nearest point to p whose normal agrees with the surface normal n (so a thin wall's other side
// does not lend its colour), or -1.
long nearest_point(const SimulationScene& scene, const Vec3& p, const Vec3& n, double radius,
                   std::vector<std::uint32_t>& buffer) {
  scene.points_in_sphere(p, radius, buffer);
  const SurfacePoints& pts = scene.points();
  long best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (const std::uint32_t i : buffer) {
    if (pts.normals[i].dot(n) < 0.5) continue;
    const double d2 = (pts.positions[i] - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = long(i);
    }
  }
  return best;
}

void blend(std::uint8_t* px, const Rgb& c, double alpha) {
  for (int k = 0; k < 3; ++k)
    px[k] = static_cast<std::uint8_t>(std::lround((1 - alpha) * px[k] + alpha * c[k]));
}

// Liang-Barsky: clips the parameter range [t0, t1] of p0 + t (p1 - p0) to the box.
bool clip2d(double x0, double y0, double x1, double y1, double xmin, double ymin, double xmax,
            double ymax, double& t0, double& t1) {
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - xmin, xmax - x0, y0 - ymin, ymax - y0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
    } else {
      const double r = q[k] / p[k];
      if (p[k] < 0)
        t0 = std::max(t0, r);
      else
        t1 = std::min(t1, r);
    }
  }
  return t0 <= t1;
}

void draw_segment(Image& img, const std::vector<float>& depth, const PinholeCamera& cam,
                  const Segment& s, int width) {
  // Clip in 3-D against a near plane in front of the eye.
  const double z_min = 1e-4;
  Vec3 a = cam.rotation.transpose() * (s.a - cam.eye);
  Vec3 b = cam.rotation.transpose() * (s.b - cam.eye);
  if (a.z() < z_min && b.z() < z_min) return;
  if (a.z() < z_min) a = a + (b - a) * ((z_min - a.z()) / (b.z() - a.z()));
  if (b.z() < z_min) b = b + (a - b) * ((z_min - b.z()) / (a.z() - b.z()));
  const double f = cam.focal_px, cx = 0.5 * cam.width, cy = 0.5 * cam.height;
  const double x0 = f * a.x() / a.z() + cx, y0 = f * a.y() / a.z() + cy;
  const double x1 = f * b.x() / b.z() + cx, y1 = f * b.y() / b.z() + cy;
  double t0 = 0, t1 = 1;
  if (!clip2d(x0, y0, x1, y1, -width, -width, cam.width + width, cam.height + width, t0, t1))
    return;
  const double len = std::max(std::abs(x1 - x0), std::abs(y1 - y0)) * (t1 - t0);
  const int steps = std::max(1, int(std::ceil(len)));
  const double iza = 1 / a.z(), izb = 1 / b.z();
  for (int i = 0; i <= steps; ++i) {
    const double t = t0 + (t1 - t0) * double(i) / steps;  // screen-space parameter
    const double x = x0 + t * (x1 - x0), y = y0 + t * (y1 - y0);
    const double z = 1 / (iza + t * (izb - iza));  // perspective-correct depth
    const int px = int(std::floor(x)), py = int(std::floor(y));
    for (int oy = -(width - 1) / 2; oy <= width / 2; ++oy) {
      for (int ox = -(width - 1) / 2; ox <= width / 2; ++ox) {
        const int qx = px + ox, qy = py + oy;
        if (qx < 0 || qy < 0 || qx >= img.width || qy >= img.height) continue;
        const std::size_t k = std::size_t(qy) * std::size_t(img.width) + std::size_t(qx);
        const bool hidden = z > double(depth[k]) * (1 + 1e-3);
        blend(&img.rgb[3 * k], s.colour, hidden ? 0.3 : 1.0);
      }
    }
  }
}

}  // namespace

Image render(const RenderScene& scene, const PinholeCamera& cam) {
  if (scene.mesh == nullptr || scene.caster == nullptr)
    throw Error("render: no mesh or ray caster given");
  if (cam.width <= 0 || cam.height <= 0) throw Error("render: the image size must be positive");
  if (scene.points != nullptr && scene.point_colours.size() != scene.points->points().size())
    throw Error("render: one colour per surface point is needed");
  Image img;
  img.width = cam.width;
  img.height = cam.height;
  const std::size_t w = std::size_t(cam.width), h = std::size_t(cam.height);
  img.rgb.resize(3 * w * h);
  std::vector<float> depth(w * h, kNoDepth);
  const TriangleMesh& mesh = *scene.mesh;
  parallel_for(
      h, scene.threads,
      [&](std::size_t y0, std::size_t y1) {
        std::vector<Vec3> origins(w, cam.eye), dirs(w);
        std::vector<RayHit> hits(w);
        std::vector<std::uint32_t> buffer;
        for (std::size_t y = y0; y < y1; ++y) {
          for (std::size_t x = 0; x < w; ++x) {
            const Vec3 d((double(x) + 0.5 - 0.5 * cam.width) / cam.focal_px,
                         (double(y) + 0.5 - 0.5 * cam.height) / cam.focal_px, 1.0);
            dirs[x] = (cam.rotation * d).normalized();
          }
          scene.caster->intersect(origins, dirs, hits);
          for (std::size_t x = 0; x < w; ++x) {
            std::uint8_t* px = &img.rgb[3 * (y * w + x)];
            const RayHit& hit = hits[x];
            if (!hit.hit()) {
              std::copy(scene.background.begin(), scene.background.end(), px);
              continue;
            }
            Vec3 n = mesh.triangle_normal(hit.triangle);
            const Vec3 p = cam.eye + hit.t * dirs[x];
            depth[y * w + x] = float(hit.t * dirs[x].dot(cam.rotation.col(2)));
            Rgb c = scene.base_colour;
            if (scene.points != nullptr) {
              // Seen from behind (open meshes), the front side's points still apply.
              const Vec3 facing = n.dot(dirs[x]) > 0 ? Vec3(-n) : n;
              long i = nearest_point(*scene.points, p, n, scene.lookup_radius, buffer);
              if (i < 0 && facing != n)
                i = nearest_point(*scene.points, p, facing, scene.lookup_radius, buffer);
              if (i >= 0) c = scene.point_colours[std::size_t(i)];
            }
            const double shade = 0.25 + 0.75 * std::abs(n.dot(dirs[x]));
            for (int k = 0; k < 3; ++k)
              px[k] = static_cast<std::uint8_t>(std::lround(std::min(255.0, c[k] * shade)));
          }
        }
      },
      8);
  for (const Segment& s : scene.segments) draw_segment(img, depth, cam, s, scene.line_width);
  return img;
}

std::vector<Segment> frustum_segments(const Frustum& f, const Pose& pose, const Rgb& colour) {
  const double tx = std::tan(0.5 * f.fov_x), ty = std::tan(0.5 * f.fov_y);
  Vec3 c[2][4];
  for (int k = 0; k < 2; ++k) {
    const double z = k == 0 ? f.z_near : f.z_far;
    const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    for (int i = 0; i < 4; ++i) c[k][i] = pose.apply(Vec3(sx[i] * z * tx, sy[i] * z * ty, z));
  }
  std::vector<Segment> out;
  for (int i = 0; i < 4; ++i) {
    out.push_back({c[0][i], c[0][(i + 1) % 4], colour});
    out.push_back({c[1][i], c[1][(i + 1) % 4], colour});
    out.push_back({c[0][i], c[1][i], colour});
  }
  return out;
}

std::string RenderOptions::validate() const {
  if (width < 16 || height < 16 || width > 16384 || height > 16384)
    return fmt::format("--size must be between 16x16 and 16384x16384, got {}x{}", width, height);
  if (camera == "iso" || camera == "front" || camera == "top" || camera == "bottom") return {};
  if (camera.rfind("view:", 0) == 0) {
    const std::string n = camera.substr(5);
    if (!n.empty() && n.find_first_not_of("0123456789") == std::string::npos) return {};
  }
  return "--camera must be iso, front, top, bottom or view:N, got '" + camera + "'";
}

namespace {

// Digits drawn with stb_easy_font at pixel (x, y), black on a white box.
void draw_label(Image& img, int x, int y, const std::string& text, int scale) {
  char buffer[8000];
  const int quads =
      stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, buffer, sizeof buffer);
  const int tw = stb_easy_font_width(const_cast<char*>(text.c_str())) * scale;
  const int th = 7 * scale;
  auto rect = [&](int x0, int y0, int x1, int y1, const Rgb& c) {
    for (int yy = std::max(0, y0); yy < std::min(img.height, y1); ++yy)
      for (int xx = std::max(0, x0); xx < std::min(img.width, x1); ++xx)
        std::copy(c.begin(), c.end(), &img.rgb[3 * (std::size_t(yy) * img.width + xx)]);
  };
  rect(x - scale, y - scale, x + tw + scale, y + th + scale, {255, 255, 255});
  const float* v = reinterpret_cast<const float*>(buffer);
  for (int q = 0; q < quads; ++q) {
    const float* p = v + q * 16;
    const int x0 = int(p[0] * scale), y0 = int(p[1] * scale);
    const int x1 = int(p[8] * scale), y1 = int(p[9] * scale);
    rect(x + std::min(x0, x1), y + std::min(y0, y1), x + std::max(x0, x1), y + std::max(y0, y1),
         {0, 0, 0});
  }
}

}  // namespace

Image render_plan(const PlanCoverage& cov, const RenderOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error(why);
  const Part& part = cov.part;
  const ScannerModel& scanner = part.scanner();
  std::vector<Rgb> colours(cov.classes.size());
  if (options.check && options.check->measured.size() != colours.size())
    throw Error(with_file(options.check->path.string(),
                          fmt::format("has {} measured flags, the plan's part {} surface points",
                                      options.check->measured.size(), colours.size())));
  for (std::size_t i = 0; i < colours.size(); ++i)
    colours[i] = options.check ? check_colour(options.check->measured[i] != 0)
                               : class_colour(cov.classes[i]);
  RenderScene scene;
  scene.mesh = &part.mesh();
  scene.caster = &part.scene().caster();
  scene.points = &part.scene();
  scene.point_colours = colours;
  scene.lookup_radius = 2.0 * part.settings().delta_max;
  scene.threads = options.threads;
  scene.line_width = std::max(1, options.height / 600);
  const Frustum& reference = scanner.reference_frustum();
  std::vector<Pose> views;
  for (std::size_t j : cov.plan.selected) views.push_back(cov.plan.candidates[j]);
  for (const Pose& v : views) {
    if (scanner.projector) {
      auto s =
          frustum_segments(scanner.projector->frustum, v * scanner.projector->pose, {31, 58, 147});
      scene.segments.insert(scene.segments.end(), s.begin(), s.end());
    } else {
      auto s = frustum_segments(reference, v, {31, 58, 147});
      scene.segments.insert(scene.segments.end(), s.begin(), s.end());
    }
    for (const Device& cam : scanner.cameras) {
      const Pose p = v * cam.pose;
      scene.segments.push_back({p.position, p.apply(Vec3(0, 0, cam.frustum.z_far)), {0, 150, 160}});
    }
  }
  // The tour through the view origins (from home and back when the plan has one).
  std::vector<Vec3> tour;
  if (cov.plan.home) tour.push_back(cov.plan.home->position);
  for (const Pose& v : views) tour.push_back(v.position);
  if (cov.plan.home) tour.push_back(cov.plan.home->position);
  for (std::size_t k = 1; k < tour.size(); ++k)
    scene.segments.push_back({tour[k - 1], tour[k], {0, 0, 0}});
  if (options.check) {  // the unmeasured regions: a marker along each one's normal
    const double len = 0.06 * part.mesh_stats().bounds.size().norm();
    for (const CheckRegion& g : options.check->regions)
      scene.segments.push_back({g.centroid, g.centroid + len * g.normal, check_colour(false)});
  }

  const BoundingBox box = part.mesh_stats().bounds;
  const Vec3 centre = box.center();
  const double radius = 0.5 * box.size().norm();
  const double fov = 35.0 * 3.14159265358979323846 / 180.0;
  const double dist = 1.05 * radius / std::sin(0.5 * fov);
  PinholeCamera cam;
  const std::string& c = options.camera;
  if (c == "iso") {
    cam = PinholeCamera::look_at(centre + dist * Vec3(1, -1, 0.8).normalized(), centre,
                                 Vec3::UnitZ(), fov, options.width, options.height);
  } else if (c == "front") {
    cam = PinholeCamera::look_at(centre - dist * Vec3::UnitY(), centre, Vec3::UnitZ(), fov,
                                 options.width, options.height);
  } else if (c == "top") {
    cam = PinholeCamera::look_at(centre + dist * Vec3::UnitZ(), centre, Vec3::UnitY(), fov,
                                 options.width, options.height);
  } else if (c == "bottom") {
    cam = PinholeCamera::look_at(centre - dist * Vec3::UnitZ(), centre, Vec3::UnitY(), fov,
                                 options.width, options.height);
  } else {
    const std::size_t n = std::stoul(c.substr(5));
    if (n < 1 || n > views.size())
      throw Error(fmt::format("--camera view:{}: the plan has views 1 to {}", n, views.size()));
    cam.eye = views[n - 1].position;
    cam.rotation = views[n - 1].orientation.toRotationMatrix();
    cam.width = options.width;
    cam.height = options.height;
    cam.focal_px = 0.5 * options.height / std::tan(0.55 * reference.fov_y);
  }
  Image img = render(scene, cam);
  // Tour numbers at the view origins.
  const int scale = std::max(1, options.height / 400);
  for (std::size_t k = 0; k < views.size(); ++k) {
    const Vec3 q = cam.project(views[k].position);
    if (q.z() <= 0 || q.x() < 0 || q.y() < 0 || q.x() >= img.width || q.y() >= img.height) continue;
    draw_label(img, int(q.x()) + 2 * scale, int(q.y()) - 8 * scale, std::to_string(k + 1), scale);
  }
  return img;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  std::string bytes;
  auto append = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), std::size_t(size));
  };
  if (!stbi_write_png_to_func(append, &bytes, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3))
    throw Error(with_file(path.string(), "cannot encode the PNG"));
  io::write_file_atomically(
      path, [&](std::ostream& out) { out.write(bytes.data(), std::streamsize(bytes.size())); },
      true);
}

}  // namespace sightline::viewer
