#include "server/dds/dds.h"

#include <cstdlib>
#include <map>
#include <mutex>

#include "engine/core/error.h"
#include "server/dds/cyclonedds_xml.h"

namespace skytopia::server::dds {

namespace {

std::string reason(dds_return_t rc) { return dds_strretcode(rc); }

dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw DdsError("DDS: " + what + ": " + reason(e));
  return e;
}

// Cyclone allows one configuration per domain in a process, set when the domain is created. The
// domain lives while any participant of this layer uses it.
struct Domains {
  std::mutex mutex;
  std::map<int, std::pair<dds_entity_t, int>> open;  // id → (domain entity, participants)
};
Domains& domains() {
  static Domains* d = new Domains;  // never destroyed: participants may outlive static teardown
  return *d;
}

}  // namespace

std::string_view loopback_config() { return kCycloneDdsXml; }

std::string default_config() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri && *uri) return uri;
  return std::string(loopback_config());
}

void check_domain(int domain, const std::string& input) {
  if (domain < 0 || domain > 230)
    throw core::InputError(input, std::to_string(domain) + " is not a DDS domain id (0-230)");
}

Participant::Participant(ParticipantOptions options) : domain_(options.domain) {
  check_domain(domain_, "DDS domain");
  const std::string config = options.config.empty() ? default_config() : options.config;
  Domains& d = domains();
  std::lock_guard lock(d.mutex);
  auto it = d.open.find(domain_);
  if (it == d.open.end()) {
    const dds_entity_t e = dds_create_domain(static_cast<dds_domainid_t>(domain_), config.c_str());
    if (e < 0)
      throw DdsError("DDS: cannot start domain " + std::to_string(domain_) + " (" + reason(e) +
                     "); check the Cyclone configuration ($CYCLONEDDS_URI)");
    it = d.open.emplace(domain_, std::make_pair(e, 0)).first;
  }
  participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_), nullptr, nullptr);
  if (participant_ < 0) {
    const dds_entity_t rc = participant_;
    if (it->second.second == 0) dds_delete(it->second.first), d.open.erase(it);
    throw DdsError("DDS: cannot join domain " + std::to_string(domain_) + ": " + reason(rc));
  }
  ++it->second.second;
}

Participant::~Participant() {
  dds_delete(participant_);
  Domains& d = domains();
  std::lock_guard lock(d.mutex);
  auto it = d.open.find(domain_);
  if (it != d.open.end() && --it->second.second == 0) {
    dds_delete(it->second.first);
    d.open.erase(it);
  }
}

namespace detail {

dds_entity_t topic(const Participant& p, const dds_topic_descriptor_t* desc,
                   const std::string& name) {
  return check(dds_create_topic(p.handle(), desc, name.c_str(), nullptr, nullptr), "topic " + name);
}

namespace {
dds_qos_t* make_qos(Qos qos) {
  dds_qos_t* q = dds_create_qos();
  switch (qos) {
    case Qos::kSensor:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 4);
      break;
    case Qos::kReliable:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      break;
    case Qos::kLatched:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
  }
  return q;
}
}  // namespace

dds_entity_t writer(const Participant& p, dds_entity_t topic, Qos qos) {
  dds_qos_t* q = make_qos(qos);
  const dds_entity_t w = dds_create_writer(p.handle(), topic, q, nullptr);
  dds_delete_qos(q);
  return check(w, "writer");
}

dds_entity_t reader(const Participant& p, dds_entity_t topic, Qos qos) {
  dds_qos_t* q = make_qos(qos);
  const dds_entity_t r = dds_create_reader(p.handle(), topic, q, nullptr);
  dds_delete_qos(q);
  return check(r, "reader");
}

void write(dds_entity_t writer, const void* sample, const std::string& topic) {
  const dds_return_t rc = dds_write(writer, sample);
  if (rc < 0) throw DdsError("DDS: write to " + topic + ": " + reason(rc));
}

int matched_readers(dds_entity_t writer) {
  dds_publication_matched_status_t s{};
  return dds_get_publication_matched_status(writer, &s) < 0 ? 0 : static_cast<int>(s.current_count);
}

int matched_writers(dds_entity_t reader) {
  dds_subscription_matched_status_t s{};
  return dds_get_subscription_matched_status(reader, &s) < 0 ? 0
                                                             : static_cast<int>(s.current_count);
}

dds_entity_t waitset_for(const Participant& p, dds_entity_t reader) {
  const dds_entity_t ws = check(dds_create_waitset(p.handle()), "waitset");
  const dds_entity_t rc = check(dds_create_readcondition(reader, DDS_ANY_STATE), "readcondition");
  check(dds_waitset_attach(ws, rc, reader), "waitset attach");
  return ws;
}

bool take(dds_entity_t reader, dds_entity_t waitset, void* out, dds_sample_info_t* info,
          std::chrono::milliseconds timeout) {
  const dds_time_t end = dds_time() + DDS_MSECS(timeout.count());
  for (;;) {
    void* buf[1] = {out};
    const dds_return_t n = dds_take(reader, buf, info, 1, 1);
    if (n < 0) throw DdsError("DDS: take: " + reason(n));
    if (n > 0 && info->valid_data) return true;
    if (n > 0) continue;  // an instance-state change with no data
    const dds_time_t now = dds_time();
    if (now >= end) return false;
    const dds_return_t w = dds_waitset_wait(waitset, nullptr, 0, end - now);
    if (w < 0) throw DdsError("DDS: wait: " + reason(w));
  }
}

bool wait(dds_entity_t waitset, std::chrono::milliseconds timeout) {
  const dds_return_t n = dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(timeout.count()));
  if (n < 0) throw DdsError("DDS: wait: " + reason(n));
  return n > 0;
}

void release(dds_entity_t entity) {
  if (entity > 0) dds_delete(entity);
}

}  // namespace detail

}  // namespace skytopia::server::dds
