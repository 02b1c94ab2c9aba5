// Rendering speed of the synthetic world (docs/synthetic.md): one stereo pair per iteration on one thread,
// cycling through the frames of a 200-frame sequence; world construction (textures, geometry) separately.
#include <benchmark/benchmark.h>

#include "cforb/synth/synthetic_world.h"

namespace {

void RenderPreset(benchmark::State& state, cforb::SynthPreset preset) {
  cforb::SynthOptions options;
  options.preset = preset;
  options.frames = 200;
  const cforb::SyntheticWorld world(options);
  cv::Mat left, right;
  int frame = 0;
  for (auto _ : state) {
    world.Render(frame, &left, &right);
    benchmark::DoNotOptimize(left.data);
    frame = (frame + 7) % options.frames;
  }
  state.counters["stereo_fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_RenderStreet(benchmark::State& state) { RenderPreset(state, cforb::SynthPreset::kStreet); }
void BM_RenderIndoor(benchmark::State& state) { RenderPreset(state, cforb::SynthPreset::kIndoor); }

void BM_BuildStreetWorld(benchmark::State& state) {
  uint32_t seed = 100;
  for (auto _ : state) {
    cforb::SynthOptions options;
    options.frames = 1100;
    options.seed = seed++;  // a fresh seed: textures are cached per seed
    const cforb::SyntheticWorld world(options);
    benchmark::DoNotOptimize(&world);
  }
}

}  // namespace

BENCHMARK(BM_RenderStreet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderIndoor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildStreetWorld)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
