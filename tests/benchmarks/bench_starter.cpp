// Generation of the built-in starter sample (burrow-cli demo).
#include <benchmark/benchmark.h>

#include "burrow/synth/starter_sample.h"

namespace {

void BM_StarterSample(benchmark::State& state) {
  burrow::synth::StarterOptions options;
  options.grains = state.range(0);
  std::size_t grains = 0;
  for (auto _ : state) {
    grains = burrow::synth::make_starter_project(options).grains.size();
    benchmark::DoNotOptimize(grains);
  }
  state.counters["grains"] = static_cast<double>(grains);
}
BENCHMARK(BM_StarterSample)->Arg(120)->Unit(benchmark::kMillisecond);

}  // namespace
