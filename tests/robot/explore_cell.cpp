// TEMPORARY exploration tool (dev build only).
#include <cstdio>
#include "sightline/robot/reachability.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/core/units.hpp"
using namespace sightline;
int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "abb-dual";
  Cell cell = cell_by_name_or_file(name, std::string(SIGHTLINE_SOURCE_DIR) + "/data", shapes::box(Vec3(0.2,0.2,0.2)));
  CollisionWorld w(cell);
  auto st = w.stats();
  std::printf("bodies %d tri %d adj %d contact %d mount %d\n", st.bodies, st.triangles, st.allowed_adjacent, st.allowed_contact, st.allowed_mounting);
  for (int a = 0; a < st.bodies; ++a) for (int b = a+1; b < st.bodies; ++b) if (w.allowed(a,b)) std::printf("  allowed %s\n", w.pair_name({a,b}).c_str());
  CollisionPair hit;
  bool c = w.in_collision(cell.home, &hit);
  std::printf("home collides %d %s\n", c, w.pair_name(hit).c_str());
  CellConfiguration z(cell.num_axes(), 0.0);
  c = w.in_collision(z, &hit);
  std::printf("zero collides %d %s\n", c, w.pair_name(hit).c_str());
  for (int r = 0; r < (int)cell.robots.size(); ++r) {
    auto t = cell.world_T_tool0(cell.home, r);
    std::printf("home tool0 %d: %.3f %.3f %.3f\n", r, t.translation().x(), t.translation().y(), t.translation().z());
  }
  // viewpoints on a sphere around the part
  std::vector<Pose> vps; std::vector<Vec3> dirs;
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    double zc = 1 - 2*(i+0.5)/n, r = std::sqrt(1-zc*zc), ph = i*2.399963;
    Vec3 d(r*std::cos(ph), r*std::sin(ph), zc);
    dirs.push_back(d);
    vps.push_back(pose_looking_along(d*0.455, -d, 0.0));
  }
  ReachabilityOptions o;
  o.threads = argc > 2 ? std::atoi(argv[2]) : 0;
  auto res = reachable_configurations(w, vps, o);
  std::printf("reachable %d/%d in %.3f s; samples %d partik %d scik %d lim %d col %d conf %d\n", res.reachable, n, res.seconds,
    res.totals.samples, res.totals.part_ik_solutions, res.totals.scanner_ik_solutions, res.totals.rejected_limits, res.totals.rejected_collision, res.totals.configurations);
  // by direction in part frame
  int bins[3][2] = {};
  for (int i = 0; i < n; ++i) { int ax = 0; Vec3 d = dirs[i]; d.cwiseAbs().maxCoeff(&ax); int s = d[ax] > 0; bins[ax][s] += res.viewpoints[i].reachable(); }
  for (int ax = 0; ax < 3; ++ax) std::printf("axis %d: - %d  + %d\n", ax, bins[ax][0], bins[ax][1]);
  return 0;
}
// debug
struct Dbg { Dbg() {
  Cell cell = cell_by_name_or_file("abb-dual", std::string(SIGHTLINE_SOURCE_DIR) + "/data", shapes::box(Vec3(0.2,0.2,0.2)));
  CollisionWorld w(cell);
  std::vector<Pose> vps{pose_looking_along(Vec3(0,0,-0.455), Vec3(0,0,1), 0.0), pose_looking_along(Vec3(0,0,0.455), Vec3(0,0,-1), 0.0)};
  auto res = reachable_configurations(w, vps, {});
  for (auto& v : res.viewpoints) {
    std::printf("vp: %zu configs\n", v.configurations.size());
    for (auto& q : v.configurations) {
      CollisionPair hit; bool c = w.in_collision(q, &hit);
      Iso3 e = cell.part_T_scanner(q);
      std::printf("  coll %d %s  pts %.3f %.3f %.3f  q:", c, w.pair_name(hit).c_str(), e.translation().x(), e.translation().y(), e.translation().z());
      for (double x : q) std::printf(" %.0f", x*57.3);
      std::printf("\n");
    }
  }
}} dbg;
