// `dem2d bench-step SCENE [--set ...] [--steps N] [--warmup M] [--sweeps K] [--trace S]`:
// runs a scene without output and prints, as one JSON object, the cost per step, per
// grain of contact detection, per contact per Gauss-Seidel sweep, and peak memory.
#pragma once
#include <string>
#include <vector>

namespace dem2d {
int bench_step_command(const std::vector<std::string>& args);
}
