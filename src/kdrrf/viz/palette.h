// The colours of every picture, in one place so that pictures of different runs read the same and
// tests can check a pixel against the colour it should have. Classes use the colour-blind-safe
// Okabe-Ito hues without their green (obstacles) and yellow (the target); trees use Paul Tol's
// "bright" scheme.
#pragma once

#include <array>

#include "kdrrf/viz/canvas.h"

namespace kdrrf::viz::palette {

inline constexpr Rgba kBackground = Rgba::hex(0xffffff);
inline constexpr Rgba kTable = Rgba::hex(0xefebe4);
inline constexpr Rgba kTableEdge = Rgba::hex(0x9c9284);
inline constexpr Rgba kGrid = Rgba::hex(0xe0dad0);  // 10 cm grid on the table
inline constexpr Rgba kObstacle = Rgba::hex(0x5e9c5a);
inline constexpr Rgba kObstacleEdge = Rgba::hex(0x2f5a2c);
inline constexpr Rgba kTarget = Rgba::hex(0xffd21f);
inline constexpr Rgba kTargetEdge = Rgba::hex(0x1a1a1a);
inline constexpr Rgba kRobot = Rgba::hex(0x4a4a4a);
inline constexpr Rgba kText = Rgba::hex(0x1a1a1a);
inline constexpr Rgba kMutedText = Rgba::hex(0x555555);
inline constexpr Rgba kRearrangePath = Rgba::hex(0x1a1a1a);
inline constexpr Rgba kTransitPath = Rgba::hex(0x6e6e6e);  // lighter: transit moves nothing
inline constexpr Rgba kChosenBranch = Rgba::hex(0x111111);

// Translucent fills over the table.
inline constexpr double kHullAlpha = 0.22;
inline constexpr double kGoalAlpha = 0.28;

inline constexpr std::array<Rgba, 8> kClasses = {
    Rgba::hex(0x0072b2),  // blue
    Rgba::hex(0xd55e00),  // vermillion
    Rgba::hex(0xcc79a7),  // reddish purple
    Rgba::hex(0x56b4e9),  // sky blue
    Rgba::hex(0x7b3f9e),  // purple
    Rgba::hex(0x8c5a3c),  // brown
    Rgba::hex(0xe69f00),  // orange
    Rgba::hex(0x7f7f7f),  // grey
};

inline constexpr std::array<Rgba, 6> kTrees = {
    Rgba::hex(0xee6677),  // red
    Rgba::hex(0x4477aa),  // blue
    Rgba::hex(0x228833),  // green
    Rgba::hex(0xaa3377),  // purple
    Rgba::hex(0x66ccee),  // cyan
    Rgba::hex(0xccbb44),  // olive
};

// The colour of sorting class k (cycling past the palette's end), and of tree k.
inline Rgba classColor(int class_id) { return kClasses[static_cast<size_t>(class_id) % kClasses.size()]; }
inline Rgba treeColor(int tree) { return kTrees[static_cast<size_t>(tree) % kTrees.size()]; }

}  // namespace kdrrf::viz::palette
