// The `street` preset: a KITTI-like drive through a town built along the trajectory's corridor.
#include <algorithm>
#include <cmath>
#include <vector>

#include "cforb/synth/builder.h"

namespace cforb::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDs = 0.25;             // path sampling step, metres
constexpr double kSegment = 2.5;         // road triangle length: chord error 2.5^2 / (8 * 28 m) = 3 cm at worst
constexpr double kCameraHeight = 1.65;   // KITTI's camera height above the road
constexpr double kFrameDt = 0.1;         // 10 Hz
constexpr double kMinRadius = 28.0;      // tightest turn; > the 20 m lawn half-width so offset curves never fold
constexpr double kViewAhead = 400.0;     // geometry further along the path than this is culled (a few pixels tall)
constexpr double kViewBehind = 45.0;

// A horizontal centreline with a curvature profile (straights and clothoid-entered arcs), plus gentle hills.
class StreetPath {
 public:
  StreetPath(double length, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    auto u = [&](double lo, double hi) { return lo + (hi - lo) * uniform(rng); };
    // Drawn before the turns, so a longer path only appends turns: the trajectory of the first N frames
    // does not depend on how many frames were asked for. Two sinusoids: at most
    // 2.5 * 2 pi / 500 + 0.6 * 2 pi / 150 = 5.7 % grade.
    for (int j = 0; j < 2; ++j) {
      hill_amp_[j] = j == 0 ? u(1.5, 2.5) : u(0.3, 0.6);
      hill_k_[j] = 2.0 * kPi / (j == 0 ? u(500.0, 900.0) : u(150.0, 260.0));
      hill_phase_[j] = u(0.0, 2.0 * kPi);
    }
    const int n = static_cast<int>(std::ceil(length / kDs)) + 2;
    std::vector<double> kappa(n, 0.0);
    double s = 90.0;  // start on a straight: the first frame sees a plain street
    double heading_end = 0.0;
    while (s < length) {
      double theta = u(25.0, 90.0) * kDeg;
      const double radius = u(kMinRadius, 75.0);
      double sign = uniform(rng) < 0.5 ? 1.0 : -1.0;
      // Keep the heading within +-85 deg of the start: the path then never comes back over itself, so
      // buildings placed along one stretch can never stand on another.
      if (std::fabs(heading_end + sign * theta) > 85.0 * kDeg) sign = -sign;
      theta = std::min(theta, 85.0 * kDeg - sign * heading_end);
      const double ramp = std::min(12.0, 0.5 * theta * radius);
      const double arc = theta * radius - ramp;  // each ramp turns by ramp * kappa / 2
      const double k = sign / radius;
      for (int i = 0; i < n; ++i) {
        const double q = i * kDs - s;
        if (q < 0.0 || q > 2.0 * ramp + arc) continue;
        kappa[i] = q < ramp ? k * q / ramp : (q < ramp + arc ? k : k * (2.0 * ramp + arc - q) / ramp);
      }
      s += 2.0 * ramp + arc + u(40.0, 170.0);
      heading_end += sign * theta;
    }
    heading_.assign(n, 0.0);
    x_.assign(n, 0.0);
    z_.assign(n, 0.0);
    kappa_ = kappa;
    for (int i = 0; i + 1 < n; ++i) {
      heading_[i + 1] = heading_[i] + 0.5 * (kappa[i] + kappa[i + 1]) * kDs;
      const double mid = 0.5 * (heading_[i] + heading_[i + 1]);
      x_[i + 1] = x_[i] + std::sin(mid) * kDs;
      z_[i + 1] = z_[i] + std::cos(mid) * kDs;
    }
  }

  double Length() const { return (static_cast<int>(heading_.size()) - 1) * kDs; }
  double Heading(double s) const { return Interp(heading_, s); }
  double Height(double s) const {
    double h = 0.0;
    for (int j = 0; j < 2; ++j) h += hill_amp_[j] * std::sin(hill_k_[j] * s + hill_phase_[j]);
    return h;
  }
  double Grade(double s) const {
    double g = 0.0;
    for (int j = 0; j < 2; ++j) g += hill_amp_[j] * hill_k_[j] * std::cos(hill_k_[j] * s + hill_phase_[j]);
    return g;
  }
  double MaxCurvature(double s0, double s1) const {
    double k = 0.0;
    for (double s = std::max(0.0, s0); s <= s1; s += kDs) k = std::max(k, std::fabs(Interp(kappa_, s)));
    return k;
  }
  Eigen::Vector3d Forward(double s) const {
    return Eigen::Vector3d(std::sin(Heading(s)), 0.0, std::cos(Heading(s)));
  }
  Eigen::Vector3d Right(double s) const {
    return Eigen::Vector3d(std::cos(Heading(s)), 0.0, -std::sin(Heading(s)));
  }
  // Map point (y down) `lateral` metres right of the centreline and `up` metres above the road surface.
  Eigen::Vector3d Point(double s, double lateral, double up) const {
    const Eigen::Vector3d right = Right(s);
    return Eigen::Vector3d(Interp(x_, s) + lateral * right.x(), -(Height(s) + up), Interp(z_, s) + lateral * right.z());
  }

 private:
  static double Interp(const std::vector<double>& v, double s) {
    const double q = std::min(std::max(s / kDs, 0.0), static_cast<double>(v.size()) - 1.000001);
    const int i = static_cast<int>(q);
    return v[i] + (q - i) * (v[i + 1] - v[i]);
  }
  std::vector<double> kappa_, heading_, x_, z_;
  double hill_amp_[2], hill_k_[2], hill_phase_[2];
};

// Speed 9 + 4.6 sin + 1.2 sin in [3.2, 14.8] m/s, integrated in closed form so frame positions are exact.
struct SpeedProfile {
  double w1, w2, p1, p2;
  double Distance(double t) const {
    return 9.0 * t - 4.6 / w1 * (std::cos(w1 * t + p1) - std::cos(p1)) -
           1.2 / w2 * (std::cos(w2 * t + p2) - std::cos(p2));
  }
};

enum Tex { kAsphalt, kPaving, kLawn, kFacade0, kObjects = kFacade0 + 4, kNumTextures };

void AddTextures(uint32_t seed, Scene* scene) {
  scene->textures.resize(kNumTextures);
  DeadLeavesParams asphalt;
  asphalt.size_log2 = 11;  // 2048 x 1.5 cm = 31 m before the road repeats
  asphalt.min_radius = 1.0, asphalt.max_radius = 40.0, asphalt.rect_fraction = 0.3, asphalt.grain = 0.05;
  scene->textures[kAsphalt] = CachedDeadLeavesTexture(asphalt, seed * 16 + 1);
  DeadLeavesParams paving;
  paving.min_radius = 2.0, paving.max_radius = 60.0, paving.rect_fraction = 0.9;
  scene->textures[kPaving] = CachedDeadLeavesTexture(paving, seed * 16 + 2);
  DeadLeavesParams lawn;
  lawn.min_radius = 1.0, lawn.max_radius = 70.0, lawn.rect_fraction = 0.15;
  scene->textures[kLawn] = CachedDeadLeavesTexture(lawn, seed * 16 + 3);
  for (int i = 0; i < 4; ++i) {
    DeadLeavesParams facade;
    facade.min_radius = 1.5, facade.max_radius = 180.0, facade.rect_fraction = 0.5 + 0.12 * i;
    scene->textures[kFacade0 + i] = CachedDeadLeavesTexture(facade, seed * 16 + 4 + i);
  }
  DeadLeavesParams objects;
  objects.min_radius = 1.0, objects.max_radius = 90.0, objects.rect_fraction = 0.5;
  scene->textures[kObjects] = CachedDeadLeavesTexture(objects, seed * 16 + 9);
}

// Road, curbs, sidewalks and lawns as triangle strips over kSegment-long pieces of the path.
void AddGround(const StreetPath& path, SceneBuilder* b) {
  struct Band {
    double lat0, lat1, up;
    Material material;
  };
  const Material asphalt{kAsphalt, 0.015, 95.0f, 40.0f};
  const Material paving{kPaving, 0.015, 110.0f, 75.0f};
  const Material lawn{kLawn, 0.03, 110.0f, 35.0f};
  const Band bands[] = {{-20.0, -11.0, 0.12, lawn}, {-11.0, -5.5, 0.12, paving}, {-5.5, 3.5, 0.0, asphalt},
                        {3.5, 11.0, 0.12, paving},  {11.0, 20.0, 0.12, lawn}};
  const Eigen::Vector3d up = -Eigen::Vector3d::UnitY();
  const Material curb{kPaving, 0.01, 90.0f, 60.0f};
  int surfaces[5];
  for (int& id : surfaces) id = b->NewSurface();
  for (double s = 0.0; s + kSegment <= path.Length(); s += kSegment) {
    const double s1 = s + kSegment;
    for (int k = 0; k < 5; ++k) {
      const Band& band = bands[k];
      const Eigen::Vector3d a = path.Point(s, band.lat0, band.up), bb = path.Point(s, band.lat1, band.up);
      const Eigen::Vector3d c = path.Point(s1, band.lat1, band.up), d = path.Point(s1, band.lat0, band.up);
      // World-fixed texture axes: the texture runs on seamlessly from one triangle to the next.
      b->AddPolygon({a, bb, c}, up, band.material, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), false, s,
                    surfaces[k]);
      b->AddPolygon({a, c, d}, up, band.material, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), false, s,
                    surfaces[k]);
    }
    for (double lat : {-5.5, 3.5}) {  // curb faces, 12 cm, facing the road
      const Eigen::Vector3d toward = path.Right(s) * (lat < 0 ? 1.0 : -1.0);
      b->AddPolygon({path.Point(s, lat, 0.12), path.Point(s, lat, 0.0), path.Point(s1, lat, 0.0),
                     path.Point(s1, lat, 0.12)},
                    toward, curb, path.Forward(s), Eigen::Vector3d::UnitY(), false, s);
    }
  }
}

// Facades (with side walls seen through the gaps) on both sides: straight chords of the offset curve, kept
// short on turns so the chord never bulges more than 0.6 m towards the road.
void AddBuildings(const StreetPath& path, SceneBuilder* b) {
  const Material facade_base{kFacade0, 0.02, 165.0f, 30.0f};
  const Eigen::Vector3d down = Eigen::Vector3d::UnitY();
  for (double side : {-1.0, 1.0}) {
    double s = b->Uniform(0.0, 8.0);
    while (s < path.Length() - 30.0) {
      if (b->Uniform(0.0, 1.0) < 0.15) {
        s += b->Uniform(6.0, 18.0);  // an open lot
        continue;
      }
      double width = b->Uniform(8.0, 24.0);
      const double kmax = path.MaxCurvature(s, s + width);
      if (kmax > 0.0) width = std::min(width, std::sqrt(8.0 * 0.6 / kmax) / (1.0 + 10.5 * kmax));
      if (width < 4.0) {
        s += 2.0;
        continue;
      }
      const double s1 = s + width;
      const double lateral = side * b->Uniform(7.2, 10.5);
      const double height = b->Uniform(6.0, 20.0);
      const double base = std::min({path.Height(s), path.Height(s1), path.Height(0.5 * (s + s1))}) - 0.3;
      Eigen::Vector3d a = path.Point(s, lateral, 0.0), c = path.Point(s1, lateral, 0.0);
      a.y() = c.y() = -base;
      const Eigen::Vector3d h = -down * height;
      const Eigen::Vector3d along = (c - a).normalized();
      const Eigen::Vector3d mid_path = path.Point(0.5 * (s + s1), 0.0, 0.0);
      Eigen::Vector3d toward = mid_path - 0.5 * (a + c);
      toward.y() = 0.0;
      toward.normalize();
      Material m = b->Vary(facade_base, 0.25);
      m.texture = kFacade0 + static_cast<int>(b->Uniform(0.0, 4.0));
      // A random quarter-turn / flip per building, so no two facades show the same pattern the same way.
      Eigen::Vector3d ds = along, dt = down;
      if (b->Uniform(0.0, 1.0) < 0.5) std::swap(ds, dt);
      if (b->Uniform(0.0, 1.0) < 0.5) ds = -ds;
      b->AddPolygon({a, c, c + h, a + h}, toward, m, ds, dt, true, s);
      const double depth = b->Uniform(6.0, 12.0);
      const Eigen::Vector3d back = -toward * depth;
      b->AddPolygon({a, a + back, a + back + h, a + h}, -along, m, -toward, down, true, s);
      b->AddPolygon({c, c + back, c + back + h, c + h}, along, m, -toward, down, true, s);
      s = s1 + (b->Uniform(0.0, 1.0) < 0.5 ? b->Uniform(0.3, 1.5) : b->Uniform(2.0, 8.0));
    }
  }
}

// Parked cars (body + cabin), poles with signs, bins and crates.
void AddObjects(const StreetPath& path, SceneBuilder* b) {
  const Material object_base{kObjects, 0.01, 150.0f, 25.0f};
  const double end = path.Length() - 10.0;
  for (double side : {-1.0, 1.0}) {
    const double car_lateral = side > 0 ? 2.55 : -4.6;  // right: in the parking strip beside our lane
    for (double s = 20.0; s < end; s += 6.5) {
      if (b->Uniform(0.0, 1.0) > 0.4 || path.MaxCurvature(s - 5.0, s + 5.0) > 1.0 / 150.0) continue;
      const Material m = b->Vary(object_base, 0.35);
      const double yaw = b->Uniform(-3.0, 3.0) * kDeg;
      const Eigen::Vector3d fwd = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * path.Forward(s);
      const double length = b->Uniform(3.9, 4.7), width = b->Uniform(1.7, 1.85);
      b->AddBox(path.Point(s, car_lateral, 0.3), fwd, length, width, b->Uniform(0.7, 0.9), m, s - 4.0);
      b->AddBox(path.Point(s, car_lateral, 0.3) - Eigen::Vector3d::UnitY() * 0.75 - fwd * 0.2, fwd, 0.55 * length,
                0.9 * width, 0.55, m, s - 4.0);
    }
    for (double s = b->Uniform(5.0, 30.0); s < end; s += b->Uniform(18.0, 40.0)) {
      const double lateral = side > 0 ? 4.0 : -6.0;
      const double height = b->Uniform(4.0, 7.0);
      const Material m = b->Vary(object_base, 0.3);
      b->AddBox(path.Point(s, lateral, 0.12), path.Forward(s), 0.16, 0.16, height, m, s - 1.0);
      if (b->Uniform(0.0, 1.0) < 0.5) {  // a sign facing the traffic
        b->AddBox(path.Point(s, lateral - side * 0.1, height - 1.5), path.Forward(s), 0.04, 0.7, 0.7,
                  b->Vary(object_base, 0.4), s - 1.0);
      }
    }
    for (double s = b->Uniform(5.0, 20.0); s < end; s += b->Uniform(8.0, 25.0)) {
      const double lateral = side * b->Uniform(4.6, 6.5);
      const double yaw = b->Uniform(0.0, 90.0) * kDeg;
      const Eigen::Vector3d fwd = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * path.Forward(s);
      b->AddBox(path.Point(s, lateral, 0.12), fwd, b->Uniform(0.5, 1.1), b->Uniform(0.5, 1.0), b->Uniform(0.8, 1.4),
                b->Vary(object_base, 0.35), s - 2.0);
    }
  }
}

}  // namespace

BuiltWorld BuildStreet(int frames, int frame_step, uint32_t seed) {
  BuiltWorld world;
  SceneBuilder builder(&world.scene, 0x5eed0000ULL + seed);
  std::mt19937_64& rng = builder.Rng();
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  SpeedProfile speed{2.0 * kPi / (40.0 + 30.0 * uniform(rng)), 2.0 * kPi / (9.0 + 5.0 * uniform(rng)),
                     2.0 * kPi * uniform(rng), 2.0 * kPi * uniform(rng)};
  const double jitter_phase[4] = {2.0 * kPi * uniform(rng), 2.0 * kPi * uniform(rng), 2.0 * kPi * uniform(rng),
                                  2.0 * kPi * uniform(rng)};
  const int base_frames = (frames - 1) * frame_step + 1;
  const double s_start = 60.0;  // road behind the first camera too
  const double s_last = s_start + speed.Distance((base_frames - 1) * kFrameDt);
  const StreetPath path(s_last + kViewAhead + 30.0, rng);

  AddTextures(seed, &world.scene);
  AddGround(path, &builder);
  AddBuildings(path, &builder);
  AddObjects(path, &builder);
  world.scene.sky_horizon = 205.0f;
  world.scene.sky_zenith_gain = 45.0f;

  for (int i = 0; i < frames; ++i) {
    const double t = i * frame_step * kFrameDt;
    const double s = s_start + speed.Distance(t);
    // Suspension: +-0.3 deg of pitch and roll at 0.7-2 Hz on top of the road's grade.
    const double pitch = std::atan(path.Grade(s)) + 0.2 * kDeg * std::sin(2.0 * kPi * 0.7 * t + jitter_phase[0]) +
                         0.1 * kDeg * std::sin(2.0 * kPi * 1.9 * t + jitter_phase[1]);
    const double roll = 0.2 * kDeg * std::sin(2.0 * kPi * 0.5 * t + jitter_phase[2]) +
                        0.1 * kDeg * std::sin(2.0 * kPi * 1.7 * t + jitter_phase[3]);
    Eigen::Isometry3d map_from_cam = Eigen::Isometry3d::Identity();
    map_from_cam.linear() = CameraRotation(path.Heading(s), pitch, roll);
    map_from_cam.translation() = path.Point(s, 0.0, kCameraHeight);
    world.map_from_cam.push_back(map_from_cam);
    world.frame_keys.push_back(s);
  }
  world.keys_behind = kViewBehind;
  world.keys_ahead = kViewAhead;
  return world;
}

}  // namespace cforb::synth
