// A thin C++ layer over Cyclone DDS's C API: a participant, and typed writers and readers of the
// types idlc generates from idl/.
//
//   dds::Participant p({.domain = 7});                      // the shipped loopback config
//   dds::Writer<geometry_msgs_msg_dds__Twist_> w(p, "rt/drone/cmd_vel", dds::Qos::kReliable);
//   w.write(twist);
//   dds::Reader<geometry_msgs_msg_dds__Twist_> r(p, "rt/drone/cmd_vel", dds::Qos::kReliable);
//   dds::Sample<geometry_msgs_msg_dds__Twist_> s;
//   if (r.take(&s, std::chrono::milliseconds(100))) use(s.value);
//
// Writers take samples whose strings and sequences point into the caller's memory (see str() and
// octets()); nothing is owned after write() returns. Readers fill a Sample, which frees what
// Cyclone allocated for it. Every call that fails throws DdsError with Cyclone's reason.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "builtin_interfaces.h"
#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"
#include "skytopia_msgs.h"
#include "std_msgs.h"

namespace skytopia::server::dds {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The Cyclone configuration shipped in server/dds/cyclonedds.xml: loopback only, with multicast
/// forced on (Cyclone 0.10 turns it off on `lo`, which caps a domain at about 10 participants).
std::string_view loopback_config();

/// The configuration a participant uses when none is given: $CYCLONEDDS_URI when it is set (a
/// file://… URI or XML, as Cyclone reads it), else loopback_config().
std::string default_config();

struct ParticipantOptions {
  int domain = 0;        ///< DDS domain id, 0..230 (ROS_DOMAIN_ID's range)
  std::string config{};  ///< Cyclone XML or a file:// URI; empty: default_config()
};

/// Throws core::InputError naming `input` unless 0 <= domain <= 230.
void check_domain(int domain, const std::string& input);

/// One domain participant. Several in one process share the domain's configuration: the first one
/// created for a domain sets it.
class Participant {
 public:
  explicit Participant(ParticipantOptions options = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return participant_; }
  int domain() const { return domain_; }

 private:
  int domain_ = 0;
  dds_entity_t participant_ = 0;
};

/// Quality of service, by what the topic carries.
enum class Qos {
  kSensor,    ///< best effort, keep the last 4: frames, odometry for display
  kReliable,  ///< reliable, keep all: commands, jobs, results
  kLatched,   ///< reliable, keep the last 1, transient-local: late joiners get the latest (status)
};

/// The idlc descriptor of a generated type, by specialisation (below, for every type in idl/).
template <class T>
struct Type;

/// A received sample; frees the strings and sequences Cyclone allocated for it.
template <class T>
struct Sample {
  T value{};
  dds_sample_info_t info{};
  Sample() = default;
  ~Sample() { clear(); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  void clear() {
    dds_sample_free(&value, Type<T>::desc(), DDS_FREE_CONTENTS);
    value = T{};
  }
};

namespace detail {
dds_entity_t topic(const Participant& p, const dds_topic_descriptor_t* desc,
                   const std::string& name);
dds_entity_t writer(const Participant& p, dds_entity_t topic, Qos qos);
dds_entity_t reader(const Participant& p, dds_entity_t topic, Qos qos);
void write(dds_entity_t writer, const void* sample, const std::string& topic);
int matched_readers(dds_entity_t writer);
int matched_writers(dds_entity_t reader);
/// Takes one sample into `out` (whose contents must be free), waiting up to `timeout`.
bool take(dds_entity_t reader, dds_entity_t waitset, void* out, dds_sample_info_t* info,
          std::chrono::milliseconds timeout);
dds_entity_t waitset_for(const Participant& p, dds_entity_t reader);
bool wait(dds_entity_t waitset, std::chrono::milliseconds timeout);
/// Deletes an entity, ignoring the error of one already gone with its participant.
void release(dds_entity_t entity);
/// Polls `done` every 10 ms until it holds (true) or `timeout` passes (false).
template <class Done>
bool wait_until(Done done, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    dds_sleepfor(DDS_MSECS(10));
  }
  return true;
}
}  // namespace detail

template <class T>
class Writer {
 public:
  Writer(const Participant& p, std::string topic, Qos qos)
      : name_(std::move(topic)),
        writer_(detail::writer(p, detail::topic(p, Type<T>::desc(), name_), qos)) {}
  ~Writer() { detail::release(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void write(const T& sample) { detail::write(writer_, &sample, name_); }
  /// Readers matched now.
  int matched() const { return detail::matched_readers(writer_); }
  /// Waits until at least `n` readers match; false on timeout.
  bool wait_matched(int n, std::chrono::milliseconds timeout) const {
    return detail::wait_until([&] { return matched() >= n; }, timeout);
  }
  const std::string& topic() const { return name_; }

 private:
  std::string name_;
  dds_entity_t writer_;
};

template <class T>
class Reader {
 public:
  Reader(const Participant& p, std::string topic, Qos qos)
      : name_(std::move(topic)),
        reader_(detail::reader(p, detail::topic(p, Type<T>::desc(), name_), qos)),
        waitset_(detail::waitset_for(p, reader_)) {}
  ~Reader() {
    detail::release(waitset_);
    detail::release(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// The next valid sample, waiting up to `timeout` (0: only what is there). False when none came;
  /// `out` is then empty.
  bool take(Sample<T>* out, std::chrono::milliseconds timeout) {
    out->clear();
    return detail::take(reader_, waitset_, &out->value, &out->info, timeout);
  }
  /// Waits up to `timeout` until a sample is there to take, without taking it.
  bool wait(std::chrono::milliseconds timeout) { return detail::wait(waitset_, timeout); }
  /// Writers matched now.
  int matched() const { return detail::matched_writers(reader_); }
  /// Waits until at least `n` writers match; false on timeout.
  bool wait_matched(int n, std::chrono::milliseconds timeout) const {
    return detail::wait_until([&] { return matched() >= n; }, timeout);
  }
  const std::string& topic() const { return name_; }

 private:
  std::string name_;
  dds_entity_t reader_;
  dds_entity_t waitset_;
};

/// A string member for a sample to be written: points into `s`, which must outlive the write.
inline char* str(const std::string& s) { return const_cast<char*>(s.c_str()); }
/// An octet sequence for a sample to be written: points into `bytes` (not released by Cyclone).
inline dds_sequence_octet octets(const std::vector<uint8_t>& bytes) {
  return dds_sequence_octet{static_cast<uint32_t>(bytes.size()),
                            static_cast<uint32_t>(bytes.size()), const_cast<uint8_t*>(bytes.data()),
                            false};
}
/// A received string member ("" for null).
inline std::string text(const char* s) { return s ? std::string(s) : std::string(); }

/// The DDS type name of T, as a ROS 2 node sees it (for example geometry_msgs::msg::dds_::Twist_).
template <class T>
std::string type_name() {
  return Type<T>::desc()->m_typename;
}

#define SKY_DDS_TYPE(C)                                               \
  template <>                                                         \
  struct Type<C> {                                                    \
    static const dds_topic_descriptor_t* desc() { return &C##_desc; } \
  }
SKY_DDS_TYPE(geometry_msgs_msg_dds__Twist_);
SKY_DDS_TYPE(geometry_msgs_msg_dds__PoseStamped_);
SKY_DDS_TYPE(nav_msgs_msg_dds__Odometry_);
SKY_DDS_TYPE(nav_msgs_msg_dds__Path_);
SKY_DDS_TYPE(sensor_msgs_msg_dds__CompressedImage_);
SKY_DDS_TYPE(skytopia_msgs_msg_dds__EpisodeSpec_);
SKY_DDS_TYPE(skytopia_msgs_msg_dds__VehicleStatus_);
SKY_DDS_TYPE(skytopia_msgs_msg_dds__FlightEvent_);
SKY_DDS_TYPE(skytopia_msgs_msg_dds__EpisodeJob_);
SKY_DDS_TYPE(skytopia_msgs_msg_dds__WorkerStatus_);
SKY_DDS_TYPE(skytopia_msgs_msg_dds__EpisodeResult_);
#undef SKY_DDS_TYPE

// Short names for the generated types.
using Twist = geometry_msgs_msg_dds__Twist_;
using PoseStamped = geometry_msgs_msg_dds__PoseStamped_;
using Odometry = nav_msgs_msg_dds__Odometry_;
using Path = nav_msgs_msg_dds__Path_;
using CompressedImage = sensor_msgs_msg_dds__CompressedImage_;
using EpisodeSpec = skytopia_msgs_msg_dds__EpisodeSpec_;
using VehicleStatus = skytopia_msgs_msg_dds__VehicleStatus_;
using FlightEvent = skytopia_msgs_msg_dds__FlightEvent_;
using EpisodeJob = skytopia_msgs_msg_dds__EpisodeJob_;
using WorkerStatus = skytopia_msgs_msg_dds__WorkerStatus_;
using EpisodeResult = skytopia_msgs_msg_dds__EpisodeResult_;

}  // namespace skytopia::server::dds
