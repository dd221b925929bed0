#include "footstep_search.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <unordered_map>
#include <unordered_set>

namespace predmap {

namespace {
constexpr int kYawBins = 16;         // closed-set resolution of the stance yaw
constexpr float kStateCell = 0.04f;  // ... and of its position, m

// Into [-pi, pi); the search's angles stay within a few turns, so a loop beats atan2.
float wrapAngle(float a) {
  const float two_pi = 2.f * static_cast<float>(M_PI);
  while (a >= static_cast<float>(M_PI)) a -= two_pi;
  while (a < -static_cast<float>(M_PI)) a += two_pi;
  return a;
}
}  // namespace

// Closed set key: (side, position bin, yaw bin, step index capped at step_cap).
std::uint64_t FootstepSearch::key(const Node& n) const {
  // Position bins of kStateCell (coarser than the map: footholds 1-2 cm apart are the
  // same choice to the search, and the state space shrinks by the square).
  const auto bx =
      static_cast<std::uint64_t>(std::floor((n.stance.x - p_.grid.origin().x()) / kStateCell));
  const auto by =
      static_cast<std::uint64_t>(std::floor((n.stance.y - p_.grid.origin().y()) / kStateCell));
  const int yaw_bin =
      static_cast<int>(std::lround((wrapAngle(n.stance.yaw) + M_PI) / (2 * M_PI) * kYawBins)) %
      kYawBins;
  return (bx << 40) | (by << 20) | (static_cast<std::uint64_t>(yaw_bin) << 12) |
         (static_cast<std::uint64_t>(std::min(std::max(n.step, 0), p_.step_cap)) << 1) |
         static_cast<std::uint64_t>(n.stance.foot);
}

namespace {
// How far the feet's midpoint lies from the goal.
float midpointDistance(const Footstep& a, const Footstep& b, const RobotPose& goal) {
  const Eigen::Vector2f mid = 0.5f * Eigen::Vector2f(a.x + b.x, a.y + b.y);
  return (mid - Eigen::Vector2f(goal.x, goal.y)).norm();
}
}  // namespace

// The feet's midpoint within goal_tolerance of the goal, heading within 0.5 rad.
bool feetAtGoal(const Footstep& latest, const Footstep& other, const RobotPose& goal,
                float tolerance) {
  return midpointDistance(latest, other, goal) <= tolerance &&
         std::abs(wrapAngle(latest.yaw - goal.yaw)) <= 0.5f;
}

bool FootstepSearch::atGoal(const Node& n, const Node& parent) const {
  return feetAtGoal(n.stance, parent.stance, p_.goal, p_.goal_tolerance);
}

ActionBounds ActionBounds::of(const std::vector<FootstepPlanner::Action>& actions) {
  ActionBounds b;
  if (actions.empty()) return b;
  b = {actions[0].dx, actions[0].dx,   actions[0].dy,
       actions[0].dy, actions[0].dyaw, actions[0].dyaw};
  for (const FootstepPlanner::Action& a : actions) {
    b.dx_min = std::min(b.dx_min, a.dx), b.dx_max = std::max(b.dx_max, a.dx);
    b.dy_min = std::min(b.dy_min, a.dy), b.dy_max = std::max(b.dy_max, a.dy);
    b.dyaw_min = std::min(b.dyaw_min, a.dyaw), b.dyaw_max = std::max(b.dyaw_max, a.dyaw);
  }
  return b;
}

// The landing in the stance foot's frame, as an action would place it (the inverse of
// run()'s placement), inside the action set's box (1 mm, 1 mrad of rounding slack).
bool FootstepSearch::withinReach(const Footstep& stance, const Footstep& landing) const {
  constexpr float kSlack = 1e-3f;
  const float sign = landing.foot == Foot::Left ? 1.f : -1.f;
  const float cy = std::cos(stance.yaw), sy = std::sin(stance.yaw);
  const float ex = landing.x - stance.x, ey = landing.y - stance.y;
  const float dx = cy * ex + sy * ey, dy = sign * (-sy * ex + cy * ey) - p_.stance_width;
  const float dyaw = sign * wrapAngle(landing.yaw - stance.yaw);
  const ActionBounds& b = p_.reach;
  return dx >= b.dx_min - kSlack && dx <= b.dx_max + kSlack && dy >= b.dy_min - kSlack &&
         dy <= b.dy_max + kSlack && dyaw >= b.dyaw_min - kSlack && dyaw <= b.dyaw_max + kSlack;
}

bool FootstepSearch::rejoin(const std::vector<Node>& nodes, int id, double t_land,
                            Plan& best) const {
  const Node& cur = nodes[id];
  std::vector<Footstep> tail;
  for (std::size_t j = 0; j < p_.rest->size(); ++j) {
    const Footstep& s = (*p_.rest)[j];
    if (s.foot != cur.swing_from.foot || !withinReach(cur.stance, s)) continue;
    const bool stance_left = cur.stance.foot == Foot::Left;
    if (!p_.validator->walkHolds(stance_left ? cur.stance : cur.swing_from,
                                 stance_left ? cur.swing_from : cur.stance, &s,
                                 p_.rest->data() + p_.rest->size(), t_land - s.time, &tail))
      continue;
    // Each old step costs at least one (an action's cost is >= 1).
    const float cost = cur.g + static_cast<float>(tail.size());
    if (best.found() && cost >= best.cost) return false;
    trace(nodes, id, cost, best);
    best.rejoined = true;
    best.rejoined_from = best.footsteps.size();
    best.footsteps.insert(best.footsteps.end(), tail.begin(), tail.end());
    return true;
  }
  return false;
}

std::vector<Footstep> FootstepSearch::path(const std::vector<Node>& nodes, int id) {
  std::vector<Footstep> rev;
  for (int i = id; i >= 0; i = nodes[i].parent) {
    rev.push_back(nodes[i].stance);
    if (nodes[i].parent < 0) rev.push_back(nodes[i].swing_from);
  }
  return {rev.rbegin(), rev.rend()};
}

void FootstepSearch::trace(const std::vector<Node>& nodes, int id, float cost, Plan& best) {
  if (best.found() && cost >= best.cost) return;
  best.footsteps = path(nodes, id);
  best.partial.clear();
  best.rejoined = false;
  best.cost = cost;
  best.status = Plan::Status::Found;
}

FootstepSearch::Node FootstepSearch::successor(const Node& cur, int id,
                                               const FootstepPlanner::Action& a, float cy, float sy,
                                               double t_land) const {
  const Foot swing_side = cur.swing_from.foot;
  const float sign = swing_side == Foot::Left ? 1.f : -1.f;
  Node n;
  n.parent = id;
  n.step = cur.step + 1;
  n.g = cur.g + a.cost;
  n.swing_from = cur.stance;
  const float lx = a.dx, ly = sign * (p_.stance_width + a.dy);
  n.stance = {
      swing_side, cur.stance.x + cy * lx - sy * ly,          cur.stance.y + sy * lx + cy * ly,
      0.f,        wrapAngle(cur.stance.yaw + sign * a.dyaw), t_land};
  return n;
}

Plan::Status FootstepSearch::run(float w, Plan& best) const {
  const FootstepHeuristic& h = *p_.heuristic;
  std::vector<Node> nodes;
  nodes.reserve(1 << 15);
  using Item = std::pair<float, int>;  // f, node
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  std::unordered_set<std::uint64_t> closed;
  closed.reserve(1 << 14);
  // The lowest f each state (closed-set bin) has been generated with: a candidate that
  // cannot beat it is not validated, since the one generated before it leaves the open set
  // first (ties go to the earlier node) and closes the bin, so it would never be expanded.
  // The search order is the same as validating it (but for a later anytime pass's pruning
  // by the best cost, which may drop the earlier node and not the later one).
  std::unordered_map<std::uint64_t, float> generated;
  generated.reserve(1 << 15);
  for (const auto& [stance, other] :
       {std::pair<Footstep, Footstep>{p_.left, p_.right}, {p_.right, p_.left}}) {
    Node n;
    n.stance = stance;
    n.swing_from = other;
    nodes.push_back(n);
    open.push({w * h.steps(stance), static_cast<int>(nodes.size()) - 1});
  }
  const auto spent = [&] {
    return best.expansions >= p_.max_expansions || elapsedMs() > p_.time_budget_ms;
  };
  while (!open.empty() && !spent()) {
    const int id = open.top().second;
    open.pop();
    if (best.found() && nodes[id].g + h.steps(nodes[id].stance) >= best.cost) continue;
    if (!closed.insert(key(nodes[id])).second) continue;
    ++best.expansions;
    const Node cur = nodes[id];
    const double t_lift = p_.start_time + cur.step * p_.step_duration;
    const double t_land = t_lift + p_.step_duration;
    if (p_.rest && rejoin(nodes, id, t_land, best)) return Plan::Status::Found;
    const float cy = std::cos(cur.stance.yaw), sy = std::sin(cur.stance.yaw);
    for (const FootstepPlanner::Action& a : *p_.actions) {
      Node n = successor(cur, id, a, cy, sy, t_land);
      const float hn = h.steps(n.stance);
      const std::uint64_t k = key(n);
      if (std::isinf(hn) || closed.count(k)) continue;
      const float f = n.g + w * hn;
      const auto seen = generated.find(k);
      const bool dominated = seen != generated.end() && seen->second <= f;
      if (dominated && !atGoal(n, cur)) continue;  // the goal test is on generation
      if (!accepts(cur, n, t_lift, t_land)) continue;
      if (!dominated) generated[k] = f;
      nodes.push_back(n);
      const int nid = static_cast<int>(nodes.size()) - 1;
      if (atGoal(n, cur)) {
        trace(nodes, nid, n.g, best);
        return Plan::Status::Found;
      }
      open.push({f, nid});
    }
  }
  keepPartial(nodes, best);
  return open.empty() ? Plan::Status::Unreachable : Plan::Status::BudgetExhausted;
}

// The first two steps lift the start feet, where the robot stands.
bool FootstepSearch::accepts(const Node& cur, Node& n, double t_lift, double t_land) const {
  const auto lift = cur.step < 2 ? StepValidator::Lift::Standing : StepValidator::Lift::Planned;
  return p_.validator->accept(cur.stance, cur.swing_from, n.stance, t_lift, t_land, lift);
}

// The candidates in order of the steps the heuristic leaves (ties: the feet's midpoint
// nearest the goal); the first whose two feet no predicted object reaches while the robot
// would stand there, to the last map (the guarantee a goal has: the walk may end there).
void FootstepSearch::keepPartial(const std::vector<Node>& nodes, Plan& best) const {
  if (best.found() || nodes.size() <= 2) return;
  const FootstepHeuristic& h = *p_.heuristic;
  struct Candidate {
    float steps, distance;
    int id;
    bool operator<(const Candidate& o) const {
      return steps < o.steps || (steps == o.steps && distance < o.distance);
    }
  };
  std::vector<Candidate> order;
  order.reserve(nodes.size() - 2);
  for (std::size_t i = 2; i < nodes.size(); ++i) {  // 0 and 1: the start feet
    const Node& n = nodes[i];
    order.push_back({h.steps(n.stance), midpointDistance(n.stance, n.swing_from, p_.goal),
                     static_cast<int>(i)});
  }
  std::sort(order.begin(), order.end());
  const float start_steps = std::min(h.steps(nodes[0].stance), h.steps(nodes[1].stance));
  constexpr double kForever = std::numeric_limits<double>::infinity();
  for (const Candidate& c : order) {
    if (!(c.steps < start_steps)) return;  // no nearer state stays free
    const Node& n = nodes[c.id];
    if (!p_.validator->standClear(n.stance, n.stance.time, kForever) ||
        !p_.validator->standClear(n.swing_from, n.stance.time, kForever))
      continue;
    best.partial = path(nodes, c.id);
    best.partial_gain = start_steps - c.steps;
    return;
  }
}

}  // namespace predmap
