#pragma once
/// A content filter on a coordination state's sender, for DdsRadio (a custom filter class of
/// Fast DDS, registered on the participants the DDS radios are on).
///
/// Why not DDS-SQL: Fast DDS 2.9.1's SQL filter clears a DynamicData on every evaluation, and that
/// throws and catches a std::invalid_argument inside (DynamicData::set_default_value). An exception
/// per evaluation is tens of µs here: on the writer side once per reader, on the reader side once
/// per multicast sample, and the write call of a 3-vehicle fleet took ~300 µs (p50). This filter
/// reads the sender, the state's first member, from the CDR payload and looks it up.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace fleet::vehicle {

/// Which senders pass. Plain C++.
class SenderSet {
 public:
  static SenderSet EveryoneBut(std::uint16_t own);
  static SenderSet OneOf(std::vector<std::uint16_t> senders);  // none: nobody passes
  bool Passes(std::uint16_t sender) const;

  /// The expressions of kSenderFilterClass; its parameters are vehicle ids (kEveryoneBut: one).
  static constexpr const char* kEveryoneBut = "everyone_but";
  static constexpr const char* kOneOf = "one_of";
  /// From a filter's expression and parameters; nullopt (and `why`) when malformed.
  static std::optional<SenderSet> Parse(std::string_view expression, const std::vector<std::string>& parameters,
                                        std::string* why = nullptr);

 private:
  bool everyone_but_ = false;
  std::vector<std::uint16_t> ids_;  // sorted: the one excluded, or those that pass
};

/// The sender of a serialized fleet::CoordinationState (its first member), nullopt when the
/// payload is too short, its encapsulation unknown or a parameter list (PL_CDR).
std::optional<std::uint16_t> SerializedSender(const unsigned char* data, std::uint32_t length);

inline constexpr const char* kSenderFilterClass = "FLEET_SENDER";

/// The factory of kSenderFilterClass filters on fleet::CoordinationState, one for the process
/// (Fast DDS keeps a pointer to it in every participant it is registered with).
class SenderFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  static SenderFilterFactory& Instance();

  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;
};

}  // namespace fleet::vehicle
