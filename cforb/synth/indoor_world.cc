// The `indoor` preset: a furnished room walked through with a hand-held rig (Tsukuba-like).
#include <cmath>
#include <vector>

#include "cforb/synth/builder.h"

namespace cforb::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFrameDt = 0.1;
// Room: x in [-4.5, 4.5], z in [-5.5, 5.5], floor y = 0, ceiling y = -2.8 (y down).
constexpr double kHalfX = 4.5, kHalfZ = 5.5, kCeiling = 2.8;
// The walk: an ellipse of semi-axes 2.0 x 2.7 m (+-0.15 m sway), which keeps the camera >= 1 m from all
// furniture (placed within 1.3 m of the walls, or inside 0.7 m of the centre).
constexpr double kPathA = 2.0, kPathB = 2.7;

enum Tex { kWallA, kWallB, kFloor, kCeilingTex, kFurniture, kPosters, kNumTextures };

void AddTextures(uint32_t seed, Scene* scene) {
  scene->textures.resize(kNumTextures);
  DeadLeavesParams p;
  p.min_radius = 1.5, p.max_radius = 150.0, p.rect_fraction = 0.6;
  scene->textures[kWallA] = CachedDeadLeavesTexture(p, seed * 16 + 1);
  p.rect_fraction = 0.35;
  scene->textures[kWallB] = CachedDeadLeavesTexture(p, seed * 16 + 2);
  p.min_radius = 1.5, p.max_radius = 80.0, p.rect_fraction = 0.9;
  scene->textures[kFloor] = CachedDeadLeavesTexture(p, seed * 16 + 3);
  p.min_radius = 2.0, p.max_radius = 120.0, p.rect_fraction = 0.5;
  scene->textures[kCeilingTex] = CachedDeadLeavesTexture(p, seed * 16 + 4);
  p.min_radius = 1.0, p.max_radius = 70.0, p.rect_fraction = 0.6;
  scene->textures[kFurniture] = CachedDeadLeavesTexture(p, seed * 16 + 5);
  p.min_radius = 1.0, p.max_radius = 40.0, p.rect_fraction = 0.3;
  scene->textures[kPosters] = CachedDeadLeavesTexture(p, seed * 16 + 6);
}

// A wall: its inward normal, its along direction and the centre of its bottom edge.
struct Wall {
  Eigen::Vector3d inward, along, base;
  double half_length;
};

std::vector<Wall> Walls() {
  return {{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d(-kHalfX, 0, 0), kHalfZ},
          {-Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitZ(), Eigen::Vector3d(kHalfX, 0, 0), kHalfZ},
          {Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0, -kHalfZ), kHalfX},
          {-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0, kHalfZ), kHalfX}};
}

void AddRoom(SceneBuilder* b) {
  const Eigen::Vector3d down = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d h = -down * kCeiling;
  int index = 0;
  for (const Wall& wall : Walls()) {
    const Eigen::Vector3d a = wall.base - wall.along * wall.half_length;
    const Eigen::Vector3d c = wall.base + wall.along * wall.half_length;
    Material m = b->Vary(Material{index % 2 == 0 ? kWallA : kWallB, 0.012, 150.0f, 50.0f}, 0.2);
    b->AddPolygon({a, c, c + h, a + h}, wall.inward, m, wall.along, down, true, 0.0);
    // Posters and a door, 1 cm proud of the wall.
    const int posters = 2 + static_cast<int>(b->Uniform(0.0, 3.0));
    for (int i = 0; i < posters; ++i) {
      const double w = b->Uniform(0.5, 1.4), ht = b->Uniform(0.4, 1.1);
      const double x = b->Uniform(-wall.half_length + 0.8, wall.half_length - 0.8 - w);
      const double y = b->Uniform(0.9, kCeiling - 0.3 - ht);
      const Eigen::Vector3d p = wall.base + wall.along * x + wall.inward * (0.01 + 0.001 * i) - down * y;
      b->AddPolygon({p, p + wall.along * w, p + wall.along * w - down * ht, p - down * ht}, wall.inward,
                    b->Vary(Material{kPosters, 0.006, 190.0f, 20.0f}, 0.3), wall.along, down, true, 0.0);
    }
    if (index == 1) {
      const Eigen::Vector3d p = wall.base + wall.along * b->Uniform(-3.0, 2.0) + wall.inward * 0.008;
      b->AddPolygon({p, p + wall.along, p + wall.along - down * 2.1, p - down * 2.1}, wall.inward,
                    Material{kFurniture, 0.01, 90.0f, 40.0f}, wall.along, down, true, 0.0);
    }
    ++index;
  }
  const Eigen::Vector3d f0(-kHalfX, 0, -kHalfZ), f1(kHalfX, 0, -kHalfZ), f2(kHalfX, 0, kHalfZ), f3(-kHalfX, 0, kHalfZ);
  b->AddPolygon({f0, f1, f2, f3}, -down, Material{kFloor, 0.012, 120.0f, 40.0f}, Eigen::Vector3d::UnitX(),
                Eigen::Vector3d::UnitZ(), true, 0.0);
  b->AddPolygon({f0 + h, f1 + h, f2 + h, f3 + h}, down, Material{kCeilingTex, 0.02, 80.0f, 140.0f},
                Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), true, 0.0);
}

void AddTable(const Eigen::Vector3d& center, const Eigen::Vector3d& forward, double length, double width,
              const Material& m, SceneBuilder* b) {
  const Eigen::Vector3d up = -Eigen::Vector3d::UnitY();
  const double height = b->Uniform(0.7, 0.78);
  b->AddBox(center + up * (height - 0.05), forward, length, width, 0.05, m, 0.0);
  const Eigen::Vector3d f = forward.normalized(), r = Eigen::Vector3d::UnitY().cross(f).normalized();
  for (double sf : {-1.0, 1.0}) {
    for (double sr : {-1.0, 1.0}) {
      b->AddBox(center + f * sf * (0.5 * length - 0.06) + r * sr * (0.5 * width - 0.06), f, 0.05, 0.05,
                height - 0.05, m, 0.0);
    }
  }
}

void AddFurniture(SceneBuilder* b) {
  const Material base{kFurniture, 0.008, 160.0f, 25.0f};
  const std::vector<Wall> walls = Walls();
  const Eigen::Vector3d up = -Eigen::Vector3d::UnitY();
  auto spot = [&](const Wall& wall, double dist, double margin) {
    return wall.base + wall.along * b->Uniform(-wall.half_length + margin, wall.half_length - margin) +
           wall.inward * dist;
  };
  for (int i = 0; i < 3; ++i) {  // shelves against the walls
    const Wall& wall = walls[static_cast<size_t>(b->Uniform(0.0, 4.0))];
    b->AddBox(spot(wall, 0.22, 1.5), wall.along, b->Uniform(1.4, 2.2), 0.4, b->Uniform(1.6, 2.1), b->Vary(base, 0.3),
              0.0);
  }
  for (int i = 0; i < 8; ++i) {  // crates, some stacked
    const Wall& wall = walls[static_cast<size_t>(b->Uniform(0.0, 4.0))];
    const double size = b->Uniform(0.4, 0.9);
    const Eigen::Vector3d p = spot(wall, b->Uniform(0.3, 1.3 - 0.5 * size), 0.8);
    const Eigen::Vector3d fwd = Eigen::AngleAxisd(b->Uniform(0.0, 1.5), Eigen::Vector3d::UnitY()) * wall.along;
    b->AddBox(p, fwd, size, size * b->Uniform(0.7, 1.0), size * b->Uniform(0.6, 1.0), b->Vary(base, 0.35), 0.0);
    if (b->Uniform(0.0, 1.0) < 0.4) {
      b->AddBox(p + up * (0.6 * size), fwd, 0.6 * size, 0.6 * size, 0.5 * size, b->Vary(base, 0.35), 0.0);
    }
  }
  for (int i = 0; i < 2; ++i) {  // tables by the walls
    const Wall& wall = walls[static_cast<size_t>(b->Uniform(0.0, 4.0))];
    AddTable(spot(wall, 0.6, 1.2), wall.along, b->Uniform(1.1, 1.6), 0.8, b->Vary(base, 0.3), b);
  }
  AddTable(Eigen::Vector3d(b->Uniform(-0.2, 0.2), 0, b->Uniform(-0.2, 0.2)), Eigen::Vector3d::UnitZ(), 1.0, 0.7,
           b->Vary(base, 0.3), b);
  {  // a sofa: seat and back
    const Wall& wall = walls[static_cast<size_t>(b->Uniform(0.0, 4.0))];
    const Eigen::Vector3d p = spot(wall, 0.5, 1.6);
    const Material m = b->Vary(base, 0.3);
    b->AddBox(p, wall.along, 2.0, 0.9, 0.45, m, 0.0);
    b->AddBox(p - wall.inward * 0.35 + up * 0.45, wall.along, 2.0, 0.2, 0.45, m, 0.0);
  }
}

}  // namespace

BuiltWorld BuildIndoor(int frames, int frame_step, uint32_t seed) {
  BuiltWorld world;
  SceneBuilder builder(&world.scene, 0x1d00000ULL + seed);
  AddTextures(seed, &world.scene);
  AddRoom(&builder);
  AddFurniture(&builder);
  world.scene.sky_horizon = 128.0f;  // never visible: the room is closed
  world.scene.sky_zenith_gain = 0.0f;

  double ph[10];
  for (double& p : ph) p = builder.Uniform(0.0, 2.0 * kPi);
  // Walk around the ellipse at 0.45-1.05 m/s, integrated in 10 ms steps.
  const double dt = 0.01;
  double phase = builder.Uniform(0.0, 2.0 * kPi);
  double t = 0.0;
  const int base_frames = (frames - 1) * frame_step + 1;
  for (int i = 0; i < base_frames; ++i) {
    const double t_frame = i * kFrameDt;
    while (t < t_frame - 1e-9) {
      const double speed = 0.75 + 0.3 * std::sin(2.0 * kPi * t / 9.0 + ph[0]);
      const double ds_dphase = std::hypot(kPathA * std::sin(phase), kPathB * std::cos(phase));
      phase += speed * dt / ds_dphase;
      t += dt;
    }
    if (i % frame_step != 0) continue;
    const double tt = t_frame;
    const double sway = 0.15 * std::sin(2.0 * kPi * tt / 11.0 + ph[1]);
    const Eigen::Vector3d radial(std::cos(phase), 0.0, std::sin(phase));
    Eigen::Vector3d position(kPathA * std::cos(phase), 0.0, kPathB * std::sin(phase));
    position += radial * sway;
    // Eye height 1.5 m with a 1.8 Hz walking bob and a slow crouch.
    position.y() =
        -(1.5 + 0.03 * std::sin(2.0 * kPi * 1.8 * tt + ph[2]) + 0.1 * std::sin(2.0 * kPi * tt / 13.0 + ph[3]));
    const double yaw = std::atan2(-kPathA * std::sin(phase), kPathB * std::cos(phase)) +
                       0.35 * std::sin(2.0 * kPi * tt / 8.0 + ph[4]);  // looking around, +-20 deg
    const double pitch = 0.12 * std::sin(2.0 * kPi * tt / 6.0 + ph[5]) + 0.03 * std::sin(2.0 * kPi * 1.1 * tt + ph[6]);
    const double roll = 0.08 * std::sin(2.0 * kPi * tt / 5.0 + ph[7]) + 0.025 * std::sin(2.0 * kPi * 1.4 * tt + ph[8]);
    Eigen::Isometry3d map_from_cam = Eigen::Isometry3d::Identity();
    map_from_cam.linear() = CameraRotation(yaw, pitch, roll);
    map_from_cam.translation() = position;
    world.map_from_cam.push_back(map_from_cam);
  }
  return world;
}

}  // namespace cforb::synth
