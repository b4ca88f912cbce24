#pragma once
/// \file tp/adversarial.hpp
/// Adversarial rays, in one include: a seeded generator of hard queries per scene, in named
/// classes (adversarial_generator.hpp); the check of any number of RSAs against the naive oracle
/// on them, closest-hit and any-hit, every answer sorted into agreement, tie, invalid or
/// disagreement (adversarial_check.hpp); and its table (adversarial_table.hpp). The classes and
/// the rules of the outcomes: docs/adversarial.md.
///
/// Typical use:
///   tp::adversarial_generator gen(scene, *prepared, seed);
///   auto rep = tp::check_adversarial(*prepared, gen, {{"bvh", bvh.timed}}, {}, "tetra:2");
///   std::cout << tp::adversarial_table({rep}, false);

#include "adversarial_check.hpp"
#include "adversarial_generator.hpp"
#include "adversarial_table.hpp"
