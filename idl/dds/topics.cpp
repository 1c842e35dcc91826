#include "idl/dds/topics.hpp"

#include "idl/dds/participant.hpp"


namespace fleet::dds_edge {

namespace eds = eprosima::fastdds::dds;

namespace {

constexpr int kLockstepDepth = 16;       // samples per key kept for a slow reader
constexpr int kMaxKeys = 300;            // instances per keyed topic (vehicles, obstacles); default is 10
constexpr int kCoordinationDepth = 16;   // per sender
constexpr int kRecordMaxInstances = 512;            // keys (vehicles) per recorded topic
constexpr int kRecordMaxSamplesPerInstance = 20000;  // backlog a slow recorder may build per key

template <class Qos>
void Apply(QosKind kind, Qos& qos) {
  switch (kind) {
    case QosKind::kPlan:
      qos.reliability().kind = eds::RELIABLE_RELIABILITY_QOS;
      qos.durability().kind = eds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = 1;
      break;
    case QosKind::kLockstep:
      // Best effort: a reliable writer wakes its event thread on every write (heartbeat timer)
      // and its readers answer with ACKNACKs — per tick that tripled the context switches and
      // halved the lockstep real-time factor. Loss is repaired by the lockstep protocol instead:
      // the simulator resends an unanswered tick, a vehicle answers a repeated tick with the
      // command it already computed (sim_node.cpp, vehicle_node.cpp).
      qos.reliability().kind = eds::BEST_EFFORT_RELIABILITY_QOS;
      qos.durability().kind = eds::VOLATILE_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = kLockstepDepth;
      break;
    case QosKind::kCoordination:
      qos.reliability().kind = eds::BEST_EFFORT_RELIABILITY_QOS;
      qos.durability().kind = eds::VOLATILE_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = kCoordinationDepth;
      break;
    case QosKind::kRecord:
      qos.reliability().kind = eds::RELIABLE_RELIABILITY_QOS;
      qos.durability().kind = eds::VOLATILE_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_ALL_HISTORY_QOS;
      // Limits, not allocations: max_samples must cover max_instances × per-instance.
      qos.resource_limits().max_instances = kRecordMaxInstances;
      qos.resource_limits().max_samples_per_instance = kRecordMaxSamplesPerInstance;
      qos.resource_limits().max_samples = kRecordMaxInstances * kRecordMaxSamplesPerInstance;
      break;
    case QosKind::kCommand:
      qos.reliability().kind = eds::RELIABLE_RELIABILITY_QOS;
      qos.durability().kind = eds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_ALL_HISTORY_QOS;
      break;
  }
  if (qos.history().kind == eds::KEEP_LAST_HISTORY_QOS) {
    qos.resource_limits().max_instances = kMaxKeys;
    qos.resource_limits().max_samples_per_instance = qos.history().depth;
    qos.resource_limits().max_samples = kMaxKeys * qos.history().depth;
  }
  // Data-sharing (opt-in, FLEET_TRANSPORT=shm) preallocates its pool from the history limits
  // (huge for KEEP_ALL) and bypasses the transport; only the lockstep topics may use it.
  if (kind != QosKind::kLockstep || !SharedMemoryAllowed()) qos.data_sharing().off();
}

}  // namespace

eds::DataWriterQos WriterQos(QosKind kind) {
  eds::DataWriterQos qos = eds::DATAWRITER_QOS_DEFAULT;
  Apply(kind, qos);
  if (kind == QosKind::kRecord) {
    // Back-pressure rather than loss when a reader falls behind.
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
  }
  return qos;
}

eds::DataReaderQos ReaderQos(QosKind kind) {
  eds::DataReaderQos qos = eds::DATAREADER_QOS_DEFAULT;
  Apply(kind, qos);
  return qos;
}

}  // namespace fleet::dds_edge
