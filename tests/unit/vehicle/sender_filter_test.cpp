// The coordination radio's content filter on the sender (vehicle/dds/sender_filter.hpp): what passes,
// the sender read from real serialized states (either byte order), and the factory's refusals.
#include "vehicle/dds/sender_filter.hpp"

#include <gtest/gtest.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/core/LoanableSequence.hpp>

#include <set>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"

namespace fleet::vehicle {
namespace {

using eprosima::fastdds::dds::IContentFilter;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using eprosima::fastrtps::types::ReturnCode_t;

SerializedPayload_t Serialized(std::uint16_t sender) {
  fleet::CoordinationState state;
  state.sender(sender);
  state.tick(123456789);
  state.gamma(4.5);
  state.sent_ns(42);
  CoordinationStatePubSubType type;
  SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&state, &payload));
  return payload;
}

// A filter made by the factory, as Fast DDS makes one (for a reader, or for a writer from the
// reader's discovery data), with string parameters.
struct Made {
  IContentFilter* filter = nullptr;
  ~Made() {
    if (filter != nullptr) SenderFilterFactory::Instance().delete_content_filter(kSenderFilterClass, filter);
  }
};

ReturnCode_t Make(Made& made, const char* expression, std::vector<const char*> parameters,
                  const char* class_name = kSenderFilterClass, const char* type = "fleet::CoordinationState") {
  eprosima::fastdds::dds::LoanableSequence<const char*> seq;
  seq.length(static_cast<eprosima::fastdds::dds::LoanableCollection::size_type>(parameters.size()));
  for (std::size_t i = 0; i < parameters.size(); ++i) seq[static_cast<int>(i)] = parameters[i];
  CoordinationStatePubSubType data_type;
  return SenderFilterFactory::Instance().create_content_filter(class_name, type, &data_type, expression, seq,
                                                               made.filter);
}

std::set<std::uint16_t> Passing(const IContentFilter& filter) {
  std::set<std::uint16_t> passing;
  for (std::uint16_t sender = 0; sender <= 40; ++sender) {
    if (filter.evaluate(Serialized(sender), {}, {})) passing.insert(sender);
  }
  return passing;
}

std::set<std::uint16_t> AllBut(std::uint16_t own) {
  std::set<std::uint16_t> ids;
  for (std::uint16_t sender = 0; sender <= 40; ++sender) {
    if (sender != own) ids.insert(sender);
  }
  return ids;
}

TEST(SenderFilterTest, ReadsTheSenderOfASerializedStateInEitherByteOrder) {
  for (const std::uint16_t sender : {0, 1, 7, 300, 65535}) {
    const SerializedPayload_t payload = Serialized(static_cast<std::uint16_t>(sender));
    EXPECT_EQ(SerializedSender(payload.data, payload.length), sender);
  }
  // Big endian, as another machine may send it: encapsulation CDR_BE, then the sender.
  char bytes[16] = {};
  eprosima::fastcdr::FastBuffer buffer(bytes, sizeof(bytes));
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  cdr << static_cast<std::uint16_t>(0x0102);
  EXPECT_EQ(static_cast<unsigned char>(bytes[4]), 0x01);
  EXPECT_EQ(SerializedSender(reinterpret_cast<const unsigned char*>(bytes), 6), 0x0102);
  // Too short for the sender, no payload: nothing read (the filter then passes nothing).
  const SerializedPayload_t payload = Serialized(7);
  EXPECT_FALSE(SerializedSender(payload.data, 5).has_value());
  EXPECT_FALSE(SerializedSender(payload.data, 0).has_value());
  EXPECT_FALSE(SerializedSender(nullptr, 16).has_value());
  // A parameter list (PL_CDR_LE: 00 03) whose first two bytes would read as sender 7: refused.
  unsigned char parameter_list[8] = {0x00, 0x03, 0x00, 0x00, 0x07, 0x00, 0x00, 0x00};
  EXPECT_FALSE(SerializedSender(parameter_list, sizeof(parameter_list)).has_value());
  parameter_list[1] = 0x01;  // the same bytes as plain CDR_LE: sender 7
  EXPECT_EQ(SerializedSender(parameter_list, sizeof(parameter_list)), 7);
}

TEST(SenderFilterTest, PassesEveryoneButItsOwnOrTheListedSenders) {
  Made made;
  ASSERT_EQ(Make(made, SenderSet::kEveryoneBut, {"3"}), ReturnCode_t::RETCODE_OK);
  ASSERT_NE(made.filter, nullptr);
  EXPECT_EQ(Passing(*made.filter), AllBut(3));

  // New parameters alone (Fast DDS passes no expression): the expression is kept.
  IContentFilter* const first = made.filter;
  ASSERT_EQ(Make(made, nullptr, {"5"}), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(made.filter, first);  // updated in place: receive threads may hold it
  EXPECT_EQ(Passing(*made.filter), AllBut(5));

  ASSERT_EQ(Make(made, SenderSet::kOneOf, {"2", "9", "2", "40"}), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(Passing(*made.filter), (std::set<std::uint16_t>{2, 9, 40}));
  ASSERT_EQ(Make(made, SenderSet::kOneOf, {}), ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(Passing(*made.filter).empty());  // no neighbour: nobody

  // A truncated sample passes no filter.
  const SerializedPayload_t payload = Serialized(9);
  SerializedPayload_t truncated(payload.length);
  std::copy(payload.data, payload.data + 5, truncated.data);
  truncated.length = 5;
  ASSERT_EQ(Make(made, SenderSet::kEveryoneBut, {"1"}), ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(made.filter->evaluate(truncated, {}, {}));
  EXPECT_TRUE(made.filter->evaluate(payload, {}, {}));
}

TEST(SenderFilterTest, TheFactoryRefusesWhatItCannotFilterAndKeepsTheFilterAsItWas) {
  Made made;
  EXPECT_EQ(Make(made, SenderSet::kEveryoneBut, {"1", "2"}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(made.filter, nullptr);
  EXPECT_EQ(Make(made, "sender <> %0", {"1"}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Make(made, SenderSet::kOneOf, {"70000"}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Make(made, SenderSet::kOneOf, {"-1"}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Make(made, SenderSet::kOneOf, {"1x"}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Make(made, SenderSet::kOneOf, {""}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Make(made, SenderSet::kOneOf, {"1"}, "DDSSQL"), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Make(made, SenderSet::kOneOf, {"1"}, kSenderFilterClass, "fleet::VehicleCommand"),
            ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(made.filter, nullptr);

  ASSERT_EQ(Make(made, SenderSet::kOneOf, {"4"}), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(Make(made, SenderSet::kEveryoneBut, {}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Make(made, nullptr, {"x"}), ReturnCode_t::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(Passing(*made.filter), std::set<std::uint16_t>{4});  // as it was

  std::string why;
  EXPECT_FALSE(SenderSet::Parse("one_of", {"65536"}, &why).has_value());
  EXPECT_NE(why.find("'65536' is not a vehicle id"), std::string::npos) << why;
  EXPECT_FALSE(SenderSet::Parse("everyone_but", {}, &why).has_value());
  EXPECT_NE(why.find("takes one vehicle id, not 0"), std::string::npos) << why;
}

}  // namespace
}  // namespace fleet::vehicle
