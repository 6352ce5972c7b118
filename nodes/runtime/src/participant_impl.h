#pragma once
// Vendor side of Participant (Fast DDS 2.9). Private to nodes/runtime.
#include <map>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "pkm/runtime/participant.h"

namespace pkm::runtime {

struct Participant::Impl {
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics;      // by full name
  std::map<std::string, eprosima::fastdds::dds::TypeSupport> types;  // by type name
  double period_s = 1e-3;
};

}  // namespace pkm::runtime
