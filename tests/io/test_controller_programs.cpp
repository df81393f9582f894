// KUKA KRL, FANUC TP and the ROS-shaped exports. Oracles: a small plan written out by hand in
// degrees (the joint targets read back from the written text must be those degrees), the FANUC
// controller values published in data/robots/README.md (J3 = deg(q3 - q2)), and the structure
// of each format parsed back line by line (captures and waits in tour order).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/robot_programs.hpp"
#include "testing/published_fk.hpp"

namespace si = sightline::io;
using sightline::deg2rad;
using sightline::Error;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::filesystem::path temp_dir() {
  const auto d = std::filesystem::temp_directory_path() /
                 ("sightline_ctrl_" +
                  std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                  "_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(d);
  return d;
}

// The hand-written plan, in degrees: home -> (via) -> view A -> view B -> home, the turntable as
// one external axis. Captures at A and B; times from a made-up cycle model (1 s per capture).
struct HandWaypoint {
  std::vector<double> deg;  // 6 axes
  double e1_deg;
  bool capture;
  double time;
};
const std::vector<std::vector<HandWaypoint>> kHandPlan{
    {{{0, -90, 90, 0, 0, 0}, 0, false, 0.0},
     {{10, -80, 80, 5, 20, -5}, 30, false, 0.5},
     {{20, -60, 100, 0, 45, 90}, 45, true, 1.25}},
    {{{20, -60, 100, 0, 45, 90}, 45, false, 2.25}, {{-30, -45, 110, -20, 60, -90}, -60, true, 3.0}},
    {{{-30, -45, 110, -20, 60, -90}, -60, false, 4.0}, {{0, -90, 90, 0, 0, 0}, 0, false, 5.5}},
};

si::RobotProgram hand_program(bool with_external) {
  si::RobotProgram p;
  p.task = "T_ROB1";
  p.robot = "KR 16-2";
  for (const auto& leg : kHandPlan) {
    std::vector<si::ProgramWaypoint> out;
    for (const auto& h : leg) {
      si::ProgramWaypoint w;
      for (double d : h.deg) w.joints.push_back(deg2rad(d));
      if (with_external) w.external = {deg2rad(h.e1_deg)};
      w.capture = h.capture;
      w.time = h.time;
      out.push_back(w);
    }
    p.legs.push_back(out);
  }
  return p;
}

// The flattened hand plan.
std::vector<HandWaypoint> hand_waypoints() {
  std::vector<HandWaypoint> v;
  for (const auto& leg : kHandPlan) v.insert(v.end(), leg.begin(), leg.end());
  return v;
}

// ---------------------------------------------------------------------------------------------
// A small KRL reader: the .dat's AXIS/E6AXIS declarations and the .src's statement sequence.

struct Krl {
  std::map<std::string, std::map<std::string, double>> targets;  // XPn -> {A1.., E1..}
  std::vector<std::string> events;  // "PTP XPn", "PTP XPn C_PTP", "WAIT SEC x", "PULSE n x",
                                    // "WAIT FOR n"
  std::string def, defdat;
};

Krl parse_krl(const si::KrlProgram& prog) {
  Krl k;
  const std::regex decl(R"(DECL (E6AXIS|AXIS) (XP\d+)=\{([^}]*)\})");
  const std::regex comp(R"(\s*([AE]\d) (-?[0-9.]+)\s*)");
  const auto dat = lines_of(prog.dat);
  EXPECT_GE(dat.size(), 3u);
  std::smatch m;
  EXPECT_TRUE(std::regex_match(dat.front(), m, std::regex(R"(DEFDAT (\w+))"))) << dat.front();
  k.defdat = m[1];
  EXPECT_EQ(dat.back(), "ENDDAT");
  for (std::size_t i = 1; i + 1 < dat.size(); ++i) {
    const std::string& l = dat[i];
    if (l.empty() || l[0] == ';' || l.rfind("EXT BAS", 0) == 0) continue;
    if (!std::regex_match(l, m, decl)) {
      ADD_FAILURE() << "not a declaration: " << l;
      continue;
    }
    EXPECT_EQ(k.targets.count(m[2]), 0u) << "declared twice: " << m[2];
    std::map<std::string, double>& t = k.targets[m[2]];
    std::stringstream parts(m[3].str());
    for (std::string c; std::getline(parts, c, ',');) {
      std::smatch cm;
      if (!std::regex_match(c, cm, comp)) {
        ADD_FAILURE() << "not an axis component: " << c;
        continue;
      }
      t[cm[1]] = std::stod(cm[2]);
    }
    EXPECT_EQ(t.size(), m[1] == "AXIS" ? 6u : 12u) << l;
  }
  const auto src = lines_of(prog.src);
  EXPECT_TRUE(std::regex_match(src.front(), m, std::regex(R"(DEF (\w+)\( \))"))) << src.front();
  k.def = m[1];
  EXPECT_EQ(src.back(), "END");
  const std::regex ptp(R"(PTP (XP\d+)( C_PTP)?)"), wait_sec(R"(WAIT SEC ([0-9.]+))"),
      pulse(R"(PULSE\(\$OUT\[(\d+)\],TRUE,([0-9.]+)\))"), wait_for(R"(WAIT FOR \$IN\[(\d+)\])");
  bool seen_bco = false;
  for (std::size_t i = 1; i + 1 < src.size(); ++i) {
    const std::string& l = src[i];
    if (l.empty() || l[0] == ';') continue;
    if (l == "PTP $AXIS_ACT") {
      EXPECT_TRUE(k.events.empty()) << "BCO run after a motion";
      seen_bco = true;
    } else if (std::regex_match(l, m, ptp)) {
      EXPECT_TRUE(seen_bco) << "PTP before the BCO run";
      k.events.push_back("PTP " + m[1].str() + (m[2].matched ? " C_PTP" : ""));
    } else if (std::regex_match(l, m, wait_sec)) {
      k.events.push_back("WAIT SEC " + m[1].str());
    } else if (std::regex_match(l, m, pulse)) {
      k.events.push_back("PULSE " + m[1].str() + " " + m[2].str());
    } else if (std::regex_match(l, m, wait_for)) {
      k.events.push_back("WAIT FOR " + m[1].str());
    } else {
      EXPECT_TRUE(l.rfind("GLOBAL INTERRUPT", 0) == 0 || l == "INTERRUPT ON 3" ||
                  l.rfind("BAS (", 0) == 0 || l.rfind("$VEL_AXIS[", 0) == 0 ||
                  l.rfind("$VEL_EXTAX[", 0) == 0 || l.rfind("$APO.CPTP=", 0) == 0)
          << "unexpected KRL line: " << l;
      EXPECT_FALSE(seen_bco && !k.events.empty()) << "set-up line among the motions: " << l;
    }
  }
  return k;
}

std::vector<std::string> expected_capture_events(const si::CaptureTrigger& t) {
  std::ostringstream settle, pulse, wait;
  settle << t.settle;
  pulse << t.pulse;
  wait << t.wait;
  std::vector<std::string> v{"WAIT SEC " + settle.str(),
                             "PULSE " + std::to_string(t.output) + " " + pulse.str()};
  if (t.wait > 0) v.push_back("WAIT SEC " + wait.str());
  if (t.done_input > 0) v.push_back("WAIT FOR " + std::to_string(t.done_input));
  return v;
}

}  // namespace

TEST(KrlProgram, JointTargetsCapturesAndWaitsInTourOrder) {
  for (int approx : {0, 10}) {
    SCOPED_TRACE("approximation " + std::to_string(approx));
    si::KrlOptions o;
    o.name = "dragon_plan";
    o.approximation_percent = approx;
    o.trigger.output = 3;
    o.trigger.done_input = 5;
    o.trigger.wait = 0.8;
    const si::KrlProgram prog = si::krl_program(hand_program(true), o);
    const Krl k = parse_krl(prog);
    EXPECT_EQ(k.def, "dragon_plan");
    EXPECT_EQ(k.defdat, "dragon_plan");
    const auto hand = hand_waypoints();
    ASSERT_EQ(k.targets.size(), hand.size());
    const auto capture = expected_capture_events(o.trigger);
    std::size_t e = 0, captures = 0;
    for (std::size_t n = 0; n < hand.size(); ++n) {
      const std::string name = "XP" + std::to_string(n + 1);
      ASSERT_TRUE(k.targets.count(name)) << name;
      const auto& t = k.targets.at(name);
      for (int j = 0; j < 6; ++j)
        EXPECT_NEAR(t.at("A" + std::to_string(j + 1)), hand[n].deg[j], 5e-5) << name;
      EXPECT_NEAR(t.at("E1"), hand[n].e1_deg, 5e-5) << name;
      for (int x = 2; x <= 6; ++x) EXPECT_EQ(t.at("E" + std::to_string(x)), 0.0);
      // Exact stop at captures and at the end; C_PTP elsewhere only with approximation.
      const bool stop = hand[n].capture || n + 1 == hand.size() || approx == 0;
      ASSERT_LT(e, k.events.size());
      EXPECT_EQ(k.events[e++], "PTP " + name + (stop ? "" : " C_PTP"));
      if (hand[n].capture) {
        ++captures;
        for (const auto& c : capture) {
          ASSERT_LT(e, k.events.size());
          EXPECT_EQ(k.events[e++], c) << "after " << name;
        }
      }
    }
    EXPECT_EQ(e, k.events.size());
    EXPECT_EQ(captures, 2u);
    EXPECT_NE(prog.src.find("$VEL_EXTAX[1]=100"), std::string::npos);
  }
  // Without external axes the targets are AXIS (6 components).
  const Krl plain = parse_krl(si::krl_program(hand_program(false)));
  EXPECT_EQ(plain.targets.at("XP1").size(), 6u);
}

TEST(KrlProgram, AJointOutsideTheControllerRangeIsAnError) {
  si::RobotProgram p = hand_program(true);
  // KR 16-2 ranges (data/robots/README.md), E1 +-180.
  const double lo[] = {-185, -155, -130, -350, -130, -350, -180},
               hi[] = {185, 35, 154, 350, 130, 350, 180};
  for (int i = 0; i < 7; ++i) {
    p.lower.push_back(deg2rad(lo[i]));
    p.upper.push_back(deg2rad(hi[i]));
  }
  EXPECT_NO_THROW((void)si::krl_program(p));
  si::RobotProgram bad = p;
  bad.legs[1][1].joints[1] = deg2rad(-160);  // A2 below -155
  try {
    (void)si::krl_program(bad);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("A2 = -160.000 deg is outside"), std::string::npos) << msg;
    EXPECT_NE(msg.find("leg 1 waypoint 1"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  bad = p;
  bad.legs[0][2].external[0] = deg2rad(181);
  EXPECT_THROW((void)si::krl_program(bad), Error);
  si::KrlOptions o;
  o.name = "9lives";
  EXPECT_FALSE(o.validate().empty());
  o = {};
  o.trigger.output = 0;
  EXPECT_FALSE(o.validate().empty());
}

// ---------------------------------------------------------------------------------------------
// TP.

namespace {

struct Tp {
  std::string name;
  std::size_t line_count = 0;
  std::vector<std::string> mn;  // instructions in order (line numbers checked and stripped)
  std::map<int, std::vector<double>> pos;  // P[n] -> J1..J6 (deg)
};

Tp parse_tp(const std::string& text) {
  Tp t;
  const auto lines = lines_of(text);
  enum { kHead, kAttr, kMn, kPos, kEnd } state = kHead;
  const std::regex numbered(R"(\s*(\d+):(.*))"), lc(R"(LINE_COUNT\s*= (\d+);)");
  const std::regex p_open(R"(P\[(\d+)\]\{)"), joint(R"(J(\d)=\s*(-?[0-9.]+) deg)");
  std::smatch m;
  int current = -1;
  for (const std::string& l : lines) {
    switch (state) {
      case kHead:
        EXPECT_TRUE(std::regex_match(l, m, std::regex(R"(/PROG  (\w+))"))) << l;
        t.name = m[1];
        state = kAttr;
        continue;
      case kAttr:
        if (l == "/ATTR") continue;
        if (std::regex_match(l, m, lc)) t.line_count = std::stoul(m[1]);
        if (l == "/MN") state = kMn;
        continue;
      case kMn:
        if (l == "/POS") {
          state = kPos;
          continue;
        }
        EXPECT_TRUE(std::regex_match(l, m, numbered)) << l;
        EXPECT_EQ(std::stoul(m[1]), t.mn.size() + 1) << l;
        t.mn.push_back(m[2]);
        continue;
      case kPos:
        if (l == "/END") {
          state = kEnd;
        } else if (std::regex_match(l, m, p_open)) {
          current = std::stoi(m[1]);
          EXPECT_EQ(t.pos.count(current), 0u);
          t.pos[current];
        } else if (l == "};") {
          EXPECT_EQ(t.pos[current].size(), 6u) << "P[" << current << "]";
          current = -1;
        } else if (l.find("J1=") != std::string::npos || l.find("J4=") != std::string::npos) {
          for (auto it = std::sregex_iterator(l.begin(), l.end(), joint);
               it != std::sregex_iterator(); ++it) {
            EXPECT_EQ(std::stoul((*it)[1]), t.pos[current].size() + 1);
            t.pos[current].push_back(std::stod((*it)[2]));
          }
        } else {
          EXPECT_TRUE(l == "   GP1:" || l.find("UF : 0, UT : 1,") != std::string::npos) << l;
        }
        continue;
      case kEnd:
        ADD_FAILURE() << "text after /END: " << l;
    }
  }
  EXPECT_EQ(state, kEnd) << "incomplete listing";
  EXPECT_EQ(t.line_count, t.mn.size());
  return t;
}

}  // namespace

TEST(TpProgram, JointTargetsWithTheJ2J3CouplingCapturesInTourOrder) {
  si::TpOptions o;
  o.name = "DRAGON";
  o.speed_percent = 40;
  o.cnt = 50;
  o.trigger.output = 2;
  o.trigger.done_input = 7;
  const Tp t = parse_tp(si::tp_program(hand_program(false), o));
  EXPECT_EQ(t.name, "DRAGON");
  const auto hand = hand_waypoints();
  ASSERT_EQ(t.pos.size(), hand.size());
  ASSERT_GE(t.mn.size(), 2u);
  EXPECT_EQ(t.mn[0], "  UFRAME_NUM=0 ;");
  EXPECT_EQ(t.mn[1], "  UTOOL_NUM=1 ;");
  const std::regex motion(R"(J P\[(\d+)\] 40% (FINE|CNT50)\s*;)");
  std::size_t i = 2;
  for (std::size_t n = 0; n < hand.size(); ++n) {
    const std::vector<double>& j = t.pos.at(int(n + 1));
    const std::vector<double>& d = hand[n].deg;
    // FANUC joint representation: J3 = deg(q3 - q2), the rest = degrees of the URDF value.
    const double want[6] = {d[0], d[1], d[2] - d[1], d[3], d[4], d[5]};
    for (int a = 0; a < 6; ++a) EXPECT_NEAR(j[a], want[a], 5e-4) << "P[" << n + 1 << "] J" << a + 1;
    std::smatch m;
    ASSERT_LT(i, t.mn.size());
    ASSERT_TRUE(std::regex_match(t.mn[i], m, motion)) << t.mn[i];
    EXPECT_EQ(std::stoul(m[1]), n + 1);
    const bool stop = hand[n].capture || n + 1 == hand.size();
    EXPECT_EQ(m[2], stop ? "FINE" : "CNT50") << t.mn[i];
    ++i;
    if (!hand[n].capture) continue;
    ASSERT_LT(i + 4, t.mn.size());
    EXPECT_EQ(t.mn[i++].rfind("  ! capture", 0), 0u);
    EXPECT_EQ(t.mn[i++], "  WAIT   0.20(sec) ;");
    EXPECT_EQ(t.mn[i++], "  DO[2]=PULSE,0.10sec ;");
    EXPECT_EQ(t.mn[i++], "  WAIT   0.80(sec) ;");
    EXPECT_EQ(t.mn[i++], "  WAIT DI[7]=ON    ;");
  }
  EXPECT_EQ(i, t.mn.size());
}

TEST(TpProgram, PublishedFanucJointValues) {
  // data/robots/README.md: the M-20iA's controller values of three configurations.
  si::RobotProgram p;
  p.task = "T_ROB1";
  std::vector<si::ProgramWaypoint> leg;
  for (const auto& c : sightline::test_data::kPublishedFkM20ia) {
    si::ProgramWaypoint w;
    w.joints.assign(c.q.begin(), c.q.end());
    leg.push_back(w);
  }
  leg.back().capture = true;
  p.legs = {leg};
  const Tp t = parse_tp(si::tp_program(p));
  int k = 0;
  for (const auto& c : sightline::test_data::kPublishedFkM20ia) {
    const auto& got = t.pos.at(++k);
    const auto via = si::controller_degrees(si::ControllerFamily::kFanuc,
                                            std::vector<double>(c.q.begin(), c.q.end()));
    for (int a = 0; a < 6; ++a) {
      EXPECT_NEAR(got[a], c.controller_deg[a], 1.01e-3) << "case " << k << " J" << a + 1;
      EXPECT_NEAR(via[a], c.controller_deg[a], 0.51e-3) << "case " << k << " J" << a + 1;
    }
  }
  // KUKA: A = degrees(q), no coupling (README: HOME A2 -90, A3 90 = q (0, -pi/2, pi/2, ...)).
  const auto kuka = si::controller_degrees(
      si::ControllerFamily::kKuka, {0, -std::numbers::pi / 2, std::numbers::pi / 2, 0, 0, 0});
  EXPECT_NEAR(kuka[1], -90, 1e-12);
  EXPECT_NEAR(kuka[2], 90, 1e-12);
}

TEST(TpProgram, AJointOutsideTheControllerRangeIsAnError) {
  si::RobotProgram p = hand_program(false);
  // M-20iA ranges (data/robots/README.md).
  const double lo[] = {-170, -100, -185, -200, -140, -270},
               hi[] = {170, 160, 273.12, 200, 140, 270};
  for (int i = 0; i < 6; ++i) {
    p.lower.push_back(deg2rad(lo[i]));
    p.upper.push_back(deg2rad(hi[i]));
  }
  EXPECT_NO_THROW((void)si::tp_program(p));
  si::RobotProgram bad = p;
  bad.legs[0][1].joints[4] = deg2rad(141);  // J5
  EXPECT_THROW((void)si::tp_program(bad), Error);
  // q3 inside the URDF's J3 range, but FANUC's J3 = q3 - q2 = 200 - (-90) = 290 is not.
  bad = p;
  bad.legs[1][0].joints[1] = deg2rad(-90);
  bad.legs[1][0].joints[2] = deg2rad(200);
  try {
    (void)si::tp_program(bad);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("q3 - q2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("290.000"), std::string::npos) << e.what();
  }
  // External axes are not written by the TP writer.
  EXPECT_THROW((void)si::tp_program(hand_program(true)), Error);
  si::TpOptions o;
  o.name = "lower";
  EXPECT_FALSE(o.validate().empty());
}

// ---------------------------------------------------------------------------------------------
// Dispatch and files.

TEST(RobotPrograms, WriteRobotProgramsPerControllerFamily) {
  const auto dir = temp_dir();
  si::CaptureTrigger trig;
  trig.output = 4;
  const si::RobotProgram kuka = hand_program(true), fanuc = hand_program(false);

  const auto k =
      si::write_robot_programs(dir, "my plan", si::ControllerFamily::kKuka, {kuka}, trig);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[0], dir / "my_plan.src");
  EXPECT_EQ(k[1], dir / "my_plan.dat");
  si::KrlOptions ko;
  ko.name = "my_plan";
  ko.trigger = trig;
  const si::KrlProgram expect_k = si::krl_program(kuka, ko);
  EXPECT_EQ(read(k[0]), expect_k.src);
  EXPECT_EQ(read(k[1]), expect_k.dat);

  const auto f = si::write_robot_programs(dir, "plan", si::ControllerFamily::kFanuc, {fanuc}, trig);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0], dir / "PLAN.ls");
  EXPECT_NE(read(f[0]).find("DO[4]=PULSE,0.10sec"), std::string::npos);

  // ABB: the same trigger in RAPID, in the first task only (do<N>).
  si::RobotProgram second = kuka;
  second.task = "T_ROB2";
  for (auto& leg : second.legs)
    for (auto& w : leg) w.external.clear();
  const auto a =
      si::write_robot_programs(dir, "plan", si::ControllerFamily::kAbb, {kuka, second}, trig);
  ASSERT_EQ(a.size(), 2u);
  const std::string r1 = read(a[0]), r2 = read(a[1]);
  std::size_t pulses = 0;
  for (std::size_t at = 0; (at = r1.find("PulseDO \\PLength:=0.1, do4;", at)) != std::string::npos;
       ++at)
    ++pulses;
  EXPECT_EQ(pulses, 2u);
  EXPECT_EQ(r2.find("PulseDO"), std::string::npos);

  // KUKA and FANUC cells have one robot: two programs are an error naming the file.
  try {
    (void)si::write_robot_programs(dir, "plan", si::ControllerFamily::kKuka, {kuka, second}, trig);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "plan.src").string() + ": ", 0), 0u) << e.what();
  }
  // A range error names the file too, and nothing is written.
  si::RobotProgram bad = fanuc;
  bad.lower.assign(6, -0.1);
  bad.upper.assign(6, 0.1);
  try {
    (void)si::write_robot_programs(dir, "bad", si::ControllerFamily::kFanuc, {bad}, trig);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "BAD.ls").string() + ": ", 0), 0u) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "BAD.ls"));
  si::ControllerFamily fam{};
  EXPECT_TRUE(si::parse_controller_family("fanuc", fam));
  EXPECT_EQ(fam, si::ControllerFamily::kFanuc);
  EXPECT_FALSE(si::parse_controller_family("KUKA", fam));
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// ROS-shaped exports.

namespace {

// "key: value" pairs of a block-style YAML list item, by key path "position.x" etc.
std::vector<std::map<std::string, double>> parse_pose_array(const std::string& text,
                                                            std::string& frame_id) {
  std::vector<std::map<std::string, double>> poses;
  std::string section;
  const std::regex kv(R"(\s*(\w+): (.*))");
  for (const std::string& l : lines_of(text)) {
    std::smatch m;
    if (l.rfind("  frame_id: ", 0) == 0) frame_id = l.substr(12);
    if (l.rfind("- position:", 0) == 0) {
      poses.emplace_back();
      section = "position";
    } else if (l == "  orientation:") {
      section = "orientation";
    } else if (!poses.empty() && l.rfind("    ", 0) == 0 && std::regex_match(l, m, kv)) {
      poses.back()[section + "." + m[1].str()] = std::stod(m[2]);
    }
  }
  return poses;
}

}  // namespace

TEST(RosExport, PoseArrayRoundTrip) {
  si::PoseList list{"part", {}};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 5; ++i) {
    sightline::Iso3 t = sightline::Iso3::Identity();
    t.linear() = Eigen::AngleAxisd(3 * u(rng), sightline::Vec3(u(rng), u(rng), u(rng)).normalized())
                     .toRotationMatrix();
    t.translation() = sightline::Vec3(u(rng), u(rng), u(rng));
    list.poses.push_back(t);
  }
  std::string frame;
  const auto got = parse_pose_array(si::pose_array_yaml(list), frame);
  EXPECT_EQ(frame, "'part'");
  ASSERT_EQ(got.size(), list.poses.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto& g = got[i];
    const sightline::Vec3 p(g.at("position.x"), g.at("position.y"), g.at("position.z"));
    EXPECT_LT((p - list.poses[i].translation()).norm(), 1e-10);
    const sightline::Quat q(g.at("orientation.w"), g.at("orientation.x"), g.at("orientation.y"),
                            g.at("orientation.z"));
    EXPECT_NEAR(q.norm(), 1.0, 1e-10);
    EXPECT_LT((q.toRotationMatrix() - list.poses[i].linear()).norm(), 1e-10);
  }
}

TEST(RosExport, JointTrajectoryNamesPositionsAndTimes) {
  si::RobotProgram p = hand_program(true);
  p.joint_names = {"joint_a1", "joint_a2", "joint_a3", "joint_a4",
                   "joint_a5", "joint_a6", "turntable"};
  const auto lines = lines_of(si::joint_trajectory_yaml(p));
  std::vector<std::string> names;
  std::vector<std::vector<double>> positions;
  std::vector<double> times;
  long long sec = -1;
  for (const std::string& l : lines) {
    if (l.rfind("- '", 0) == 0) names.push_back(l.substr(3, l.size() - 4));
    if (l.rfind("- positions: [", 0) == 0) {
      std::vector<double> v;
      std::stringstream ss(l.substr(14, l.size() - 15));
      for (std::string tok; std::getline(ss, tok, ',');) v.push_back(std::stod(tok));
      positions.push_back(v);
    }
    if (l.rfind("    sec: ", 0) == 0) sec = std::stoll(l.substr(9));
    if (l.rfind("    nanosec: ", 0) == 0 && !positions.empty())
      times.push_back(double(sec) + 1e-9 * double(std::stoll(l.substr(13))));
  }
  EXPECT_EQ(names, p.joint_names);
  // Every waypoint (distinct times: the capture time separates a view's arrival from the next
  // leg's start) with the URDF radians and the external axis last.
  const auto hand = hand_waypoints();
  ASSERT_EQ(positions.size(), hand.size());
  ASSERT_EQ(times.size(), hand.size());
  for (std::size_t n = 0; n < hand.size(); ++n) {
    ASSERT_EQ(positions[n].size(), 7u);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(positions[n][j], deg2rad(hand[n].deg[j]), 1e-10);
    EXPECT_NEAR(positions[n][6], deg2rad(hand[n].e1_deg), 1e-10);
    EXPECT_NEAR(times[n], hand[n].time, 1e-9);
  }
  // The same point twice (same time, same positions) is written once; a jump at the same time
  // or a time going back is an error.
  si::RobotProgram dup = p;
  dup.legs[1][0].time = dup.legs[0].back().time;
  EXPECT_EQ(lines_of(si::joint_trajectory_yaml(dup)).size() + 7, lines.size());  // 7 lines a point
  si::RobotProgram jump = dup;
  jump.legs[1][0].joints[0] += 0.1;
  EXPECT_THROW((void)si::joint_trajectory_yaml(jump), Error);
  si::RobotProgram back = p;
  back.legs[2][1].time = 0.1;
  EXPECT_THROW((void)si::joint_trajectory_yaml(back), Error);

  const auto dir = temp_dir();
  const auto files = si::write_ros_exports(dir, "plan", {{"part", {}}, {"base_link", {}}}, {p});
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], dir / "plan_views_part.yaml");
  EXPECT_EQ(files[1], dir / "plan_views_base_link.yaml");
  EXPECT_EQ(files[2], dir / "plan_trajectory_T_ROB1.yaml");
  EXPECT_EQ(read(files[2]), si::joint_trajectory_yaml(p));
  std::filesystem::remove_all(dir);
}

// A timed program: every writer commands the numbers its waypoints carry. Oracles: the
// documented roundings (speeddata = ceil of the peaks in mm/s and deg/s; the largest standard
// zone within the blend's tool0 reach; KRL $APO.CPTP = round(100 reach / 90 deg); TP CNT =
// round(100 lambda)), the fractions as percent overrides, fine / exact stops where the model
// stops.
namespace {

si::RobotProgram timed_program() {
  si::RobotProgram p;
  p.task = "T_ROB1";
  p.timed = true;
  p.speed_fraction = 0.8;
  p.acceleration_fraction = 0.5;
  const double d = 3.14159265358979 / 180;
  std::vector<si::ProgramWaypoint> leg;
  for (int w = 0; w < 4; ++w) {
    si::ProgramWaypoint wp;
    wp.joints = {0.1 * w, -0.2 * w, 0.05 * w, 0.0, 0.3 * w, 0.0};
    wp.time = 0.7 * w;
    if (w > 0) {
      wp.move_time = 0.7;
      wp.tcp_speed = 1.2345 + w;         // m/s -> 2235, 3235, 4235 mm/s
      wp.orientation_speed = 100.2 * d;  // -> 101 deg/s
    }
    wp.stop = w == 0 || w == 3;
    wp.capture = w == 3;
    if (!wp.stop) {
      wp.corner_factor = w == 1 ? 0.456 : 0.999;
      wp.blend_axis = (w == 1 ? 9.0 : 45.4) * d;  // -> CPTP 10, 50
      wp.blend_tcp = w == 1 ? 0.0123 : 0.0009;    // -> z10, z0
    }
    leg.push_back(wp);
  }
  p.legs = {leg};
  return p;
}

}  // namespace

TEST(RobotPrograms, TimedProgramsCommandTheirNumbers) {
  EXPECT_EQ(si::rapid_zone_at_most(0.5), "z0");
  EXPECT_EQ(si::rapid_zone_at_most(1.0), "z1");
  EXPECT_EQ(si::rapid_zone_at_most(9.99), "z5");
  EXPECT_EQ(si::rapid_zone_at_most(12.3), "z10");
  EXPECT_EQ(si::rapid_zone_at_most(170), "z150");
  EXPECT_EQ(si::rapid_zone_at_most(900), "z200");
  const si::RobotProgram p = timed_program();

  const std::string rapid = si::rapid_module(p);
  EXPECT_NE(rapid.find("CONST speeddata sl_v0_w1 := [2235,101,5000,1000];"), std::string::npos)
      << rapid;
  EXPECT_NE(rapid.find("CONST speeddata sl_v0_w3 := [4235,101,5000,1000];"), std::string::npos);
  EXPECT_EQ(rapid.find("sl_v0_w0"), std::string::npos);  // the leg's start: no move
  EXPECT_NE(rapid.find("AccSet 50, 100;"), std::string::npos);
  EXPECT_NE(rapid.find("MoveAbsJ sl_l0_w0, v500, fine, tool0;"), std::string::npos);
  EXPECT_NE(rapid.find("MoveAbsJ sl_l0_w1, sl_v0_w1, z10, tool0;  ! 0.700 s"), std::string::npos);
  EXPECT_NE(rapid.find("MoveAbsJ sl_l0_w2, sl_v0_w2, z0, tool0;"), std::string::npos);
  EXPECT_NE(rapid.find("MoveAbsJ sl_l0_w3, sl_v0_w3, fine, tool0;"), std::string::npos);
  const auto v = si::rapid_speed_values(p.legs[0][2]);
  EXPECT_EQ(v[0], 3235.0);
  EXPECT_EQ(v[1], 101.0);

  si::KrlOptions ko;
  const auto krl = si::krl_program(p, ko).src;
  EXPECT_NE(krl.find("$VEL_AXIS[1]=80\n"), std::string::npos) << krl;
  EXPECT_NE(krl.find("$ACC_AXIS[6]=50\n"), std::string::npos);
  EXPECT_NE(krl.find("$APO.CPTP=10\nPTP XP2 C_PTP ; 0.700 s\n"), std::string::npos) << krl;
  EXPECT_NE(krl.find("$APO.CPTP=50\nPTP XP3 C_PTP"), std::string::npos);
  EXPECT_NE(krl.find("PTP XP4 ; 0.700 s\n"), std::string::npos);
  EXPECT_NE(krl.find("PTP XP1\n"), std::string::npos);

  const auto tp = si::tp_program(p, si::TpOptions{});
  EXPECT_NE(tp.find("J P[1] 80% FINE ACC50"), std::string::npos) << tp;
  EXPECT_NE(tp.find("J P[2] 80% CNT46 ACC50"), std::string::npos);
  EXPECT_NE(tp.find("J P[3] 80% CNT100 ACC50"), std::string::npos);
  EXPECT_NE(tp.find("J P[4] 80% FINE ACC50"), std::string::npos);

  // Samples go between the waypoints in time order, waypoint -1.
  si::RobotProgram s = p;
  for (double t : {0.35, 1.05, 1.75}) {
    si::ProgramSample smp;
    smp.time = t;
    smp.joints = {t, 0, 0, 0, 0, 0};
    s.samples.push_back(smp);
  }
  std::istringstream csv(si::trajectory_csv({s}));
  std::vector<std::string> rows;
  for (std::string line; std::getline(csv, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 1u + 4u + 3u);
  EXPECT_EQ(rows[2].rfind("T_ROB1,0.350000,0,-1,0,20.053523,", 0), 0u) << rows[2];
  EXPECT_EQ(rows[4].rfind("T_ROB1,1.050000,0,-1,0,", 0), 0u) << rows[4];
  EXPECT_EQ(rows[6].rfind("T_ROB1,1.750000,0,-1,0,", 0), 0u) << rows[6];
  EXPECT_EQ(rows[7].rfind("T_ROB1,2.100000,0,3,1,", 0), 0u) << rows[7];
}
