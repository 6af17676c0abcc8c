#pragma once
// The paper's own figures (Section III), which the report sets beside ours and the verdicts
// judge against. Internal to src/experiment.

namespace fusionmap::experiment {

/// Experiment 2: the base's ATE is 9-36 times the proposed's; at v 0.3, w 0.78 about 0.1 m vs 0.01 m.
constexpr double kPaperRatioMin = 9.0, kPaperRatioMax = 36.0;
constexpr double kPaperFastestBaseM = 0.1, kPaperFastestProposedM = 0.01;
/// Experiment 3: points of the 2 s scan's map.
constexpr long kPaperBasePoints = 83902, kPaperProposedPoints = 188190;
constexpr double kPaperDensityRatio = static_cast<double>(kPaperProposedPoints) / kPaperBasePoints;
/// Experiment 4: mean mapping time over 5 runs, s.
constexpr double kPaperBaseMappingS = 158.0, kPaperProposedMappingS = 110.4;
constexpr double kPaperMappingRatio = kPaperBaseMappingS / kPaperProposedMappingS;

}  // namespace fusionmap::experiment
