/* Another vendor's reader of a --ros2-names fleet: Cyclone DDS subscribes to the given ROS 2
   topics with the ROS 2 type names (firefleet_msgs::msg::dds_::<Type>_, from idlc), counts the
   samples of each for SECONDS (or until every topic has had a sample and a result was read),
   and prints one JSON object: {"topics": {NAME: count, ...},
   "last_tick_tau": T, "result_digest": "..."}. Each topic gets two readers, reliable +
   transient-local (the latched topics' history) and best-effort (which also matches the
   best-effort radio writers), both of a subscriber in partition "*" (firefleet's writers publish in
   their identity's partition). A digest
   read from the wire is used only when NUL-terminated within its bound.
   Usage: cyclone_reader DOMAIN SECONDS rt/TOPIC=Type... */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "firefleet_msgs_dds.h"
#include "ros2_types.h"

#define MAX_TOPICS 64

static int fail(const char* what, const char* detail) {
  fprintf(stderr, "cyclone_reader: error: %s%s\n", what, detail);
  return 1;
}

int main(int argc, char** argv) {
  if (argc < 4) return fail("usage: cyclone_reader DOMAIN SECONDS rt/TOPIC=Type...", "");
  char* end = NULL;
  const long domain = strtol(argv[1], &end, 10);
  if (*end != '\0' || domain < 0 || domain > 232) return fail("bad domain ", argv[1]);
  const double seconds = strtod(argv[2], &end);
  if (*end != '\0' || !(seconds > 0 && seconds < 600)) return fail("bad SECONDS ", argv[2]);
  const int n = argc - 3;
  if (n > MAX_TOPICS) return fail("too many topics", "");

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) return fail("cannot create a participant on that domain", "");
  const char* partitions[] = {"*"};
  dds_qos_t* reliable = dds_create_qos();
  dds_qset_reliability(reliable, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(reliable, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(reliable, DDS_HISTORY_KEEP_LAST, 64);
  dds_qos_t* best_effort = dds_create_qos();
  dds_qset_reliability(best_effort, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(best_effort, DDS_HISTORY_KEEP_LAST, 64);
  dds_qos_t* in_partitions = dds_create_qos();  // partitions are the subscriber's QoS
  dds_qset_partition(in_partitions, 1, partitions);
  const dds_entity_t subscriber = dds_create_subscriber(participant, in_partitions, NULL);
  dds_delete_qos(in_partitions);
  if (subscriber < 0) return fail("cannot create a subscriber", "");

  const char* names[MAX_TOPICS];
  const char* types[MAX_TOPICS];
  dds_entity_t readers[MAX_TOPICS][2];
  long long counts[MAX_TOPICS] = {0};
  for (int i = 0; i < n; ++i) {
    char* spec = argv[3 + i];
    char* eq = strchr(spec, '=');
    if (eq == NULL) return fail("want rt/TOPIC=Type, got ", spec);
    *eq = '\0';
    names[i] = spec;
    types[i] = eq + 1;
    const dds_topic_descriptor_t* descriptor = NULL;
    for (const struct Ros2Type* t = kRos2Types; t->name != NULL; ++t) {
      if (strcmp(t->name, types[i]) == 0) descriptor = t->descriptor;
    }
    if (descriptor == NULL) return fail("no such type ", types[i]);
    const dds_entity_t topic = dds_create_topic(participant, descriptor, names[i], NULL, NULL);
    if (topic < 0) return fail("cannot create topic ", names[i]);
    readers[i][0] = dds_create_reader(subscriber, topic, reliable, NULL);
    readers[i][1] = dds_create_reader(subscriber, topic, best_effort, NULL);
    if (readers[i][0] < 0 || readers[i][1] < 0) return fail("cannot create a reader of ", names[i]);
  }

  long long last_tau = -1;
  char digest[17] = "";
  void* samples[16] = {NULL};
  dds_sample_info_t infos[16];
  struct timespec start, now;
  clock_gettime(CLOCK_MONOTONIC, &start);
  for (;;) {
    for (int i = 0; i < n; ++i) {
      for (int r = 0; r < 2; ++r) {
        int got;
        while ((got = dds_take(readers[i][r], samples, infos, 16, 16)) > 0) {
          for (int k = 0; k < got; ++k) {
            if (!infos[k].valid_data) continue;
            ++counts[i];
            if (strcmp(types[i], "WorldTick") == 0) {
              const firefleet_msgs_msg_dds__WorldTick_* t = samples[k];
              if (t->tau > last_tau) last_tau = t->tau;
            } else if (strcmp(types[i], "EpisodeResult") == 0) {
              const firefleet_msgs_msg_dds__EpisodeResult_* e = samples[k];
              const size_t len = strnlen(e->forest_digest, sizeof e->forest_digest);
              if (len < sizeof e->forest_digest && len < sizeof digest) memcpy(digest, e->forest_digest, len + 1);
            }
          }
          dds_return_loan(readers[i][r], samples, got);
        }
      }
    }
    int all = digest[0] != '\0';
    for (int i = 0; i < n; ++i) all = all && counts[i] > 0;
    if (all) break;
    clock_gettime(CLOCK_MONOTONIC, &now);
    if ((double)(now.tv_sec - start.tv_sec) + 1e-9 * (double)(now.tv_nsec - start.tv_nsec) >= seconds) break;
    dds_sleepfor(DDS_MSECS(20));
  }
  printf("{\"topics\": {");
  for (int i = 0; i < n; ++i) printf("%s\"%s\": %lld", i ? ", " : "", names[i], counts[i]);
  printf("}, \"last_tick_tau\": %lld, \"result_digest\": \"%s\"}\n", last_tau, digest);
  dds_delete_qos(reliable);
  dds_delete_qos(best_effort);
  dds_delete(participant);
  return 0;
}
