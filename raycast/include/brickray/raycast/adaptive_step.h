/// @file adaptive_step.h
/// A step that follows the data (`--adaptive-step E`, DVR with the 1D function). Each skip-map
/// region gets a shift s in [0, BR_ADAPTIVE_SHIFTS]: the largest s at which every table entry
/// its values can reach has an opacity (per lattice step, step-corrected) of at most
/// a_s = 1 - (1 - E)^(1 / 2^s), so that 2^s steps of it hold at most E. A lattice sample i is
/// taken iff i is a multiple of 2^s of its own region (and wants level 0), and its opacity is
/// corrected to 2^s steps: 1 - (1 - alpha)^(2^s). That rule is a function of i alone, so every
/// lossless skipping method stays bit-identical to method none, and the CPU reference follows
/// it exactly (ReferenceOptions::adaptiveRegions).
///
/// The bound: a long step replaces 2^s samples whose opacities are each at most a_s with one
/// of at most a_s, so the fine and the long composite of that stretch both hold at most E, and
/// each long step (including the up to 2^s - 1 steps where a ray enters or leaves the region
/// off the multiple) changes the pixel by at most 2E times the transmittance in front of it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace brickray {

/// Row s - 1 (s = 1 .. BR_ADAPTIVE_SHIFTS) of (table.size() + 1) entries: prefix sums over
/// `table` (step-corrected) of (alpha > 1 - (1 - bound)^(1 / 2^s)).
std::vector<uint32_t> adaptivePrefix(const std::vector<glm::vec4>& table, double bound);

/// The shift of a region whose values map to table coordinates [cLo, cHi] (data value * scale +
/// offset); a region without values (cLo > cHi) gets the largest. `prefix` is adaptivePrefix's
/// for a table of `tableSize` entries. Mirrors br_regionShift in raycast.comp.
int adaptiveShift(const std::vector<uint32_t>& prefix, int tableSize, float cLo, float cHi);

/// Whether any entry of `table` has an opacity in (0, a_1]: otherwise only regions whose every
/// value has opacity 0 get a shift, where every sample contributes nothing either way, and the
/// frame is drawn without the rule (bit-identical, and without its cost per step).
bool adaptiveStepsMatter(const std::vector<glm::vec4>& table, const std::vector<uint32_t>& prefix);

}  // namespace brickray
