#include "vehicle/core/fault_change.hpp"

#include <sstream>

namespace fleet::vehicle {

namespace {

std::string LinksText(const FaultChange& change) {
  if (change.links.empty()) return "all links";
  std::string text;
  for (const auto& [from, to] : change.links) {
    text += (text.empty() ? "" : ",") + std::to_string(from) + "->" + std::to_string(to);
  }
  return text;
}

}  // namespace

std::string ApplyFaultChange(NetworkFaultModel& network, const FaultChange& change, std::uint64_t m,
                             std::int64_t max_delay_ticks) {
  std::ostringstream what;
  bool ok = true;
  switch (change.kind) {
    case FaultChange::Kind::kLoss:
      if (change.links.empty()) {
        ok = network.SetLoss(change.loss, m);
      } else {
        for (const auto& [from, to] : change.links) ok = network.SetLinkLoss(from, to, change.loss, m) && ok;
      }
      what << "loss " << change.loss << " on " << LinksText(change);
      break;
    case FaultChange::Kind::kCut:
      for (const auto& [from, to] : change.links) ok = network.CutLink(from, to, m) && ok;
      what << "cut " << LinksText(change);
      break;
    case FaultChange::Kind::kRestore:
      for (const auto& [from, to] : change.links) ok = network.RestoreLink(from, to, m) && ok;
      what << "restored " << LinksText(change);
      break;
    case FaultChange::Kind::kTopology: {
      Topology topology;
      if (change.topology == "all_to_all") {
        topology.kind = Topology::Kind::kAllToAll;
      } else if (change.topology == "ring") {
        topology.kind = Topology::Kind::kRing;
      } else if (change.topology == "line") {
        topology.kind = Topology::Kind::kLine;
      } else if (change.topology == "edges") {
        topology.kind = Topology::Kind::kEdges;
        topology.edges = change.links;
      } else {
        ok = false;  // an unknown name used to become all_to_all
      }
      if (ok) ok = network.SetTopology(topology, m);
      what << "topology " << change.topology << (change.topology == "edges" ? " " + LinksText(change) : "");
      break;
    }
    case FaultChange::Kind::kDelay:
      // In 64 bits: the check delay_ticks + 1 <= table size overflowed an int for the largest ones.
      ok = change.delay_ticks >= 0 && change.delay_ticks <= max_delay_ticks &&
           network.SetDelay(static_cast<int>(change.delay_ticks), m);
      what << "delay " << change.delay_ticks << " ticks";
      break;
  }
  if (!ok) return "rejected (" + what.str() + "): an unknown vehicle, or a value out of range";
  return what.str();
}

}  // namespace fleet::vehicle
