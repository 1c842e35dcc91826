#include "vehicle/dds/sender_filter.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstring>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <spdlog/spdlog.h>

namespace fleet::vehicle {

namespace {

using eprosima::fastrtps::types::ReturnCode_t;

// One filter instance: its set is replaced whole when the reader's parameters change, while
// Fast DDS's receive threads may be evaluating it.
class SenderFilter final : public eprosima::fastdds::dds::IContentFilter {
 public:
  SenderFilter(std::string expression, SenderSet set)
      : expression_(std::move(expression)), set_(std::make_shared<const SenderSet>(std::move(set))) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    const auto sender = SerializedSender(payload.data, payload.length);
    return sender && std::atomic_load(&set_)->Passes(*sender);
  }

  const std::string& expression() const { return expression_; }
  void Update(std::string expression, SenderSet set) {
    expression_ = std::move(expression);
    std::atomic_store(&set_, std::make_shared<const SenderSet>(std::move(set)));
  }

 private:
  std::string expression_;  // kept for an update of the parameters alone
  std::shared_ptr<const SenderSet> set_;
};

std::optional<std::uint16_t> ParseId(const std::string& text) {
  std::uint16_t id = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, id);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return id;
}

}  // namespace

SenderSet SenderSet::EveryoneBut(std::uint16_t own) {
  SenderSet set;
  set.everyone_but_ = true;
  set.ids_ = {own};
  return set;
}

SenderSet SenderSet::OneOf(std::vector<std::uint16_t> senders) {
  SenderSet set;
  std::sort(senders.begin(), senders.end());
  senders.erase(std::unique(senders.begin(), senders.end()), senders.end());
  set.ids_ = std::move(senders);
  return set;
}

bool SenderSet::Passes(std::uint16_t sender) const {
  return std::binary_search(ids_.begin(), ids_.end(), sender) != everyone_but_;
}

std::optional<SenderSet> SenderSet::Parse(std::string_view expression, const std::vector<std::string>& parameters,
                                          std::string* why) {
  std::vector<std::uint16_t> ids;
  for (const std::string& p : parameters) {
    const auto id = ParseId(p);
    if (!id) {
      if (why) *why = "parameter '" + p + "' is not a vehicle id (0-65535)";
      return std::nullopt;
    }
    ids.push_back(*id);
  }
  if (expression == kEveryoneBut) {
    if (ids.size() != 1) {
      if (why) *why = std::string(kEveryoneBut) + " takes one vehicle id, not " + std::to_string(ids.size());
      return std::nullopt;
    }
    return EveryoneBut(ids.front());
  }
  if (expression == kOneOf) return OneOf(std::move(ids));
  if (why) *why = "expression '" + std::string(expression) + "' is neither " + kEveryoneBut + " nor " + kOneOf;
  return std::nullopt;
}

std::optional<std::uint16_t> SerializedSender(const unsigned char* data, std::uint32_t length) {
  if (data == nullptr) return std::nullopt;
  try {
    // fastcdr reads without writing; its buffer type takes a non-const pointer.
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<unsigned char*>(data)), length);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    // A parameter list (PL_CDR) does not begin with the first member: not a state of this type.
    if (cdr.getDDSCdrPlFlag() == eprosima::fastcdr::Cdr::DDS_CDR_WITH_PL) return std::nullopt;
    std::uint16_t sender = 0;
    cdr >> sender;
    return sender;
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return std::nullopt;  // too short, or an encapsulation fastcdr does not know
  }
}

SenderFilterFactory& SenderFilterFactory::Instance() {
  static SenderFilterFactory factory;
  return factory;
}

ReturnCode_t SenderFilterFactory::create_content_filter(const char* filter_class_name, const char* type_name,
                                                        const eprosima::fastdds::dds::TopicDataType*,
                                                        const char* filter_expression,
                                                        const ParameterSeq& filter_parameters,
                                                        eprosima::fastdds::dds::IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kSenderFilterClass) != 0 ||
      type_name == nullptr || std::strcmp(type_name, "fleet::CoordinationState") != 0) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  auto* existing = static_cast<SenderFilter*>(filter_instance);
  const std::string expression =
      filter_expression != nullptr ? filter_expression : (existing != nullptr ? existing->expression() : "");
  std::vector<std::string> parameters;
  for (eprosima::fastdds::dds::LoanableCollection::size_type i = 0; i < filter_parameters.length(); ++i) {
    parameters.emplace_back(filter_parameters[i] != nullptr ? filter_parameters[i] : "");
  }
  std::string why;
  auto set = SenderSet::Parse(expression, parameters, &why);
  if (!set) {
    spdlog::warn("{} filter refused: {}", kSenderFilterClass, why);
    return ReturnCode_t::RETCODE_BAD_PARAMETER;  // the instance, if any, keeps its set
  }
  if (existing != nullptr) {
    existing->Update(expression, std::move(*set));
  } else {
    filter_instance = new SenderFilter(expression, std::move(*set));
  }
  return ReturnCode_t::RETCODE_OK;
}

ReturnCode_t SenderFilterFactory::delete_content_filter(const char* filter_class_name,
                                                        eprosima::fastdds::dds::IContentFilter* filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kSenderFilterClass) != 0) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  delete static_cast<SenderFilter*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

}  // namespace fleet::vehicle
