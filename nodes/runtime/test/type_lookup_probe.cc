// A generic DDS reader with no compiled-in types, as a DDS tool is (Cyclone DDS's API only, no
// pkm header): it finds a writer of TOPIC through the built-in DCPSPublication topic, resolves its
// type through the type lookup service (XTypes type information), creates a reader of that type
// and takes samples. Prints what it found; exit 0 when a sample of the resolved type arrived.
//   type_lookup_probe --domain D --topic NAME [--config FILE] [--timeout S]
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  int domain = 0;
  double timeout_s = 10;
  std::string topic, config;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--domain") domain = std::atoi(argv[i + 1]);
    if (a == "--topic") topic = argv[i + 1];
    if (a == "--config") config = argv[i + 1];
    if (a == "--timeout") timeout_s = std::atof(argv[i + 1]);
  }
  if (!config.empty()) {
    const std::string uri = "file://" + config;
    if (dds_create_domain(static_cast<dds_domainid_t>(domain), uri.c_str()) < 0) return 2;
  }
  const dds_entity_t pp =
      dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  const dds_entity_t pubs =
      dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long long>(timeout_s * 1e3));
  dds_typeinfo_t* type_info = nullptr;
  std::string type_name;
  while (!type_info && std::chrono::steady_clock::now() < until) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const int n = dds_take(pubs, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!infos[i].valid_data || topic != e->topic_name) continue;
      type_name = e->type_name;
      const dds_typeinfo_t* ti = nullptr;
      if (dds_builtintopic_get_endpoint_type_info(const_cast<dds_builtintopic_endpoint_t*>(e),
                                                  &ti) == DDS_RETCODE_OK &&
          ti) {
        type_info = const_cast<dds_typeinfo_t*>(ti);
        break;
      }
      std::printf("writer of %s (type %s) found, without type information\n", topic.c_str(),
                  type_name.c_str());
    }
    // The loan keeps type_info alive while we use it: returned at exit.
    if (!type_info && n > 0) dds_return_loan(pubs, samples, n);
    if (!type_info) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!type_info) {
    std::printf("no type information for %s (type %s)\n", topic.c_str(),
                type_name.empty() ? "?" : type_name.c_str());
    return 1;
  }
  dds_topic_descriptor_t* desc = nullptr;
  const dds_return_t rc =
      dds_create_topic_descriptor(DDS_FIND_SCOPE_GLOBAL, pp, type_info, DDS_SECS(5), &desc);
  if (rc != DDS_RETCODE_OK || !desc) {
    std::printf("type lookup of %s failed: %s\n", type_name.c_str(), dds_strretcode(rc));
    return 1;
  }
  std::printf("resolved %s: %u bytes, %u keys\n", desc->m_typename, desc->m_size, desc->m_nkeys);
  const dds_entity_t t = dds_create_topic(pp, desc, topic.c_str(), nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  const dds_entity_t reader = dds_create_reader(pp, t, qos, nullptr);
  dds_delete_qos(qos);
  if (t < 0 || reader < 0) {
    std::printf("cannot read %s with the resolved type: %s\n", topic.c_str(),
                dds_strretcode(t < 0 ? t : reader));
    return 1;
  }
  while (std::chrono::steady_clock::now() < until) {
    void* samples[1] = {};
    dds_sample_info_t info;
    if (dds_take(reader, samples, &info, 1, 1) > 0 && info.valid_data) {
      std::printf("sample of %s decoded with the resolved type\n", desc->m_typename);
      dds_return_loan(reader, samples, 1);
      return 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::printf("no sample of %s within %.1f s\n", topic.c_str(), timeout_s);
  return 1;
}
