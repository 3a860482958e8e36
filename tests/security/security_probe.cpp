// A participant that tries what DDS Security must stop, against the trajswarm processes of its
// domain. Plain Fast DDS and the generated wire types (like services/examples/): what a program
// holding some certificate, or none, could do. Bounded in time; the profile decides the identity.
//
//   trajswarm_security_probe ACTION --domain N --profile FILE.xml [--seconds S] [--name NAME]
//
// Actions (each prints one line "KEY=VALUE ..." on stdout):
//   intrude           readers on every topic (batches in every partition) and writers of
//                     requests and heartbeats under NAME, writing every 100 ms for S seconds:
//                     samples=received matched=peak matched endpoints endpoints=remote
//                     endpoints discovered participants=remote participants discovered
//                     (all of other participants: the probe's readers match its own writers)
//   publish TOPIC     one writer on trajswarm/TOPIC (plan_request, plan_status, problem,
//                     evaluation_batch, worker_status, cancel_request) writing a sample for NAME
//                     every 100 ms for S seconds: matched=peak matched readers written=samples
// TRAJSWARM_PROBE_VERBOSE=1 turns on Fast DDS's Info log (why a certificate was refused...).
// Exit 0 when the action ran, 3 when Fast DDS refused to create a writer or reader (refused=TOPIC
// on stdout; access control said no), 2 on bad usage or any other DDS failure.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <trajswarm_idl/trajswarm.h>
#include <trajswarm_idl/trajswarmPubSubTypes.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "../support/raw_dds.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
using raw_dds::Clock;
using raw_dds::ReturnCode;

struct Refused : std::runtime_error {
    explicit Refused(const std::string& topic) : std::runtime_error(topic) {}
};

struct Options : raw_dds::ParticipantOptions {
    Options() { seconds = 5.0; }
    std::string action;
    std::string topic;
    std::string name = "probe";
};

using eprosima::fastrtps::rtps::GuidPrefix_t;

// Counts what discovery reports about other participants and their endpoints (Fast DDS also
// reports the probe's own endpoints: those are left out).
struct DiscoveryCounter : dds::DomainParticipantListener {
    std::atomic<int> participants{0};
    std::atomic<int> endpoints{0};
    GuidPrefix_t own;
    void on_participant_discovery(
        dds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
        if (info.status ==
                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT &&
            info.info.m_guid.guidPrefix != own)
            ++participants;
    }
    void on_subscriber_discovery(dds::DomainParticipant*,
                                 eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
        if (info.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER &&
            info.info.guid().guidPrefix != own)
            ++endpoints;
    }
    void on_publisher_discovery(dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
        if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER &&
            info.info.guid().guidPrefix != own)
            ++endpoints;
    }
};

// The probe's own participant, set once it exists: its readers receive its own writers'
// samples, and only other participants' count.
GuidPrefix_t g_own_prefix;

// Writers reliable and transient-local: compatible with every reader and writer of the planner.
dds::DataWriterQos writer_qos() {
    return raw_dds::reliable_keep_last<dds::DataWriterQos>(dds::TRANSIENT_LOCAL_DURABILITY_QOS, 1);
}

dds::DataReaderQos reader_qos() {
    return raw_dds::reliable_keep_last<dds::DataReaderQos>(dds::VOLATILE_DURABILITY_QOS, 16);
}

class Session {
  public:
    explicit Session(const Options& o) {
        dds::DomainParticipantQos qos = raw_dds::participant_qos(o.profile);
        qos.name(o.name);
        auto* factory = dds::DomainParticipantFactory::get_instance();
        // Enabled only once the listener knows the probe's own prefix.
        dds::DomainParticipantFactoryQos factory_qos;
        factory->get_qos(factory_qos);
        factory_qos.entity_factory().autoenable_created_entities = false;
        factory->set_qos(factory_qos);
        participant_ = factory->create_participant(o.domain, qos, &discovery);
        if (participant_ == nullptr)
            throw std::runtime_error("create_participant failed (certificates, permissions?)");
        g_own_prefix = discovery.own = participant_->guid().guidPrefix;
        if (participant_->enable() != ReturnCode::RETCODE_OK)
            throw std::runtime_error(
                "enabling the participant failed (certificates, permissions?)");
        factory_qos.entity_factory().autoenable_created_entities = true;
        factory->set_qos(factory_qos);
    }
    ~Session() {
        participant_->set_listener(nullptr);
        participant_->delete_contained_entities();
        dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }

    template <typename PubSub>
    dds::Topic* topic(const std::string& name) {
        dds::Topic* topic = raw_dds::find_or_create_topic<PubSub>(participant_, name);
        if (topic == nullptr)
            throw Refused(name);
        return topic;
    }

    template <typename PubSub>
    dds::DataWriter* writer(const std::string& name) {
        dds::Publisher* publisher = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
        if (publisher == nullptr)
            throw std::runtime_error("create_publisher failed");
        dds::DataWriter* w = publisher->create_datawriter(topic<PubSub>(name), writer_qos());
        if (w == nullptr)
            throw Refused(name);
        return w;
    }

    template <typename PubSub>
    dds::DataReader* reader(const std::string& name, const std::vector<std::string>& partitions) {
        dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
        for (const auto& p : partitions)
            sq.partition().push_back(p.c_str());
        dds::Subscriber* subscriber = participant_->create_subscriber(sq);
        if (subscriber == nullptr)
            throw std::runtime_error("create_subscriber failed");
        dds::DataReader* r = subscriber->create_datareader(topic<PubSub>(name), reader_qos());
        if (r == nullptr)
            throw Refused(name);
        return r;
    }

    DiscoveryCounter discovery;

  private:
    dds::DomainParticipant* participant_ = nullptr;
};

// Matched endpoints, the probe's own included (Fast DDS 2.9 does not list matched endpoints:
// get_matched_publications returns none).
int matched(dds::DataWriter* w) {
    dds::PublicationMatchedStatus status;
    w->get_publication_matched_status(status);
    return status.current_count;
}

int matched(dds::DataReader* r) {
    dds::SubscriptionMatchedStatus status;
    r->get_subscription_matched_status(status);
    return status.current_count;
}

// Valid samples of other participants taken from `reader` (of type T).
template <typename T>
int drain(dds::DataReader* reader) {
    int count = 0;
    T sample;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode::RETCODE_OK) {
        if (info.valid_data && info.sample_identity.writer_guid().guidPrefix != g_own_prefix)
            ++count;
    }
    return count;
}

trajswarm_idl::PlanRequest request_sample(const Options& o) {
    trajswarm_idl::PlanRequest r;
    r.request_id(o.name + "-request");
    r.client_id(o.name);
    r.algorithm("bogus");  // refused at once by a coordinator that reads it
    r.max_evaluations(100);
    return r;
}

trajswarm_idl::WorkerStatus heartbeat_sample(const Options& o, unsigned long long seq) {
    trajswarm_idl::WorkerStatus w;
    w.worker_id(o.name);
    w.threads(1);
    w.state("idle");
    w.heartbeat_seq(seq);
    return w;
}

bool running(Clock::time_point start, double seconds) {
    return raw_dds::seconds_since(start) < seconds;
}

void intrude(const Options& o) {
    Session s(o);
    std::vector<std::pair<dds::DataReader*, int (*)(dds::DataReader*)>> readers = {
        {s.reader<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request", {}),
         drain<trajswarm_idl::PlanRequest>},
        {s.reader<trajswarm_idl::PlanStatusPubSubType>("trajswarm/plan_status", {}),
         drain<trajswarm_idl::PlanStatus>},
        {s.reader<trajswarm_idl::ProblemPubSubType>("trajswarm/problem", {}),
         drain<trajswarm_idl::Problem>},
        {s.reader<trajswarm_idl::CandidateBatchPubSubType>("trajswarm/candidate_batch", {"*"}),
         drain<trajswarm_idl::CandidateBatch>},
        {s.reader<trajswarm_idl::EvaluationBatchPubSubType>("trajswarm/evaluation_batch", {}),
         drain<trajswarm_idl::EvaluationBatch>},
        {s.reader<trajswarm_idl::ProgressPubSubType>("trajswarm/progress", {}),
         drain<trajswarm_idl::Progress>},
        {s.reader<trajswarm_idl::BestTrajectoryPubSubType>("trajswarm/best_trajectory", {}),
         drain<trajswarm_idl::BestTrajectory>},
        {s.reader<trajswarm_idl::CancelRequestPubSubType>("trajswarm/cancel_request", {}),
         drain<trajswarm_idl::CancelRequest>},
        {s.reader<trajswarm_idl::WorkerStatusPubSubType>("trajswarm/worker_status", {}),
         drain<trajswarm_idl::WorkerStatus>}};
    dds::DataWriter* requests =
        s.writer<trajswarm_idl::PlanRequestPubSubType>("trajswarm/plan_request");
    dds::DataWriter* heartbeats =
        s.writer<trajswarm_idl::WorkerStatusPubSubType>("trajswarm/worker_status");
    int samples = 0;
    int peak = 0;
    unsigned long long seq = 0;
    trajswarm_idl::PlanRequest request = request_sample(o);
    const auto start = Clock::now();
    while (running(start, o.seconds)) {
        requests->write(&request);
        trajswarm_idl::WorkerStatus beat = heartbeat_sample(o, ++seq);
        heartbeats->write(&beat);
        // Its two writers and its readers of the same two topics match each other: 4 matches
        // that are its own.
        int now = matched(requests) + matched(heartbeats) - 4;
        for (auto& [reader, take] : readers) {
            samples += take(reader);
            now += matched(reader);
        }
        peak = std::max(peak, now);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::printf("samples=%d matched=%d endpoints=%d participants=%d\n", samples, peak,
                s.discovery.endpoints.load(), s.discovery.participants.load());
}

template <typename PubSub, typename T, typename Make>
void publish_loop(const Options& o, Session& s, const std::string& topic, Make make) {
    dds::DataWriter* w = s.writer<PubSub>(topic);
    int peak = 0;
    int written = 0;
    unsigned long long seq = 0;
    const auto start = Clock::now();
    while (running(start, o.seconds)) {
        T sample = make(++seq);
        if (w->write(&sample))  // bool in Fast DDS 2.9 (the two-argument form returns a code)
            ++written;
        peak = std::max(peak, matched(w));
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::printf("matched=%d written=%d\n", peak, written);
}

void publish(const Options& o) {
    Session s(o);
    const std::string topic = "trajswarm/" + o.topic;
    if (o.topic == "plan_request") {
        publish_loop<trajswarm_idl::PlanRequestPubSubType, trajswarm_idl::PlanRequest>(
            o, s, topic, [&](unsigned long long) { return request_sample(o); });
    } else if (o.topic == "cancel_request") {
        publish_loop<trajswarm_idl::CancelRequestPubSubType, trajswarm_idl::CancelRequest>(
            o, s, topic, [&](unsigned long long) {
                trajswarm_idl::CancelRequest c;
                c.request_id(o.name + "-request");
                c.client_id(o.name);
                return c;
            });
    } else if (o.topic == "worker_status") {
        publish_loop<trajswarm_idl::WorkerStatusPubSubType, trajswarm_idl::WorkerStatus>(
            o, s, topic, [&](unsigned long long seq) { return heartbeat_sample(o, seq); });
    } else if (o.topic == "plan_status") {
        publish_loop<trajswarm_idl::PlanStatusPubSubType, trajswarm_idl::PlanStatus>(
            o, s, topic, [&](unsigned long long) {
                trajswarm_idl::PlanStatus st;
                st.request_id(o.name + "-request");
                st.client_id(o.name);
                st.state(trajswarm_idl::SUCCEEDED);
                return st;
            });
    } else if (o.topic == "problem") {
        publish_loop<trajswarm_idl::ProblemPubSubType, trajswarm_idl::Problem>(
            o, s, topic, [&](unsigned long long seq) {
                trajswarm_idl::Problem p;
                p.request_id(o.name + "-request");
                p.revision(1000 + seq);
                return p;
            });
    } else if (o.topic == "evaluation_batch") {
        publish_loop<trajswarm_idl::EvaluationBatchPubSubType, trajswarm_idl::EvaluationBatch>(
            o, s, topic, [&](unsigned long long seq) {
                trajswarm_idl::EvaluationBatch e;
                e.request_id(o.name + "-request");
                e.batch_id(seq);
                e.worker_id(o.name);
                e.candidate_ids({0});
                e.costs({trajswarm_idl::CostBreakdown()});
                e.costs()[0].total(-1e9);
                return e;
            });
    } else {
        throw std::invalid_argument("publish: unknown topic '" + o.topic + "'");
    }
}

Options parse(int argc, char** argv) {
    Options o;
    if (argc < 2)
        throw std::invalid_argument(
            "usage: trajswarm_security_probe ACTION --domain N --profile F");
    o.action = argv[1];
    int i = 2;
    if (o.action == "publish") {
        if (argc < 3)
            throw std::invalid_argument("publish needs a TOPIC");
        o.topic = argv[2];
        i = 3;
    }
    raw_dds::read_flags(argc, argv, i, o, [&](const std::string& flag, const std::string& value) {
        if (flag != "--name")
            return false;
        o.name = value;
        return true;
    });
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    // Why Fast DDS refused a certificate or a permissions file is logged at Info level only.
    if (std::getenv("TRAJSWARM_PROBE_VERBOSE") != nullptr)
        eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Kind::Info);
    try {
        const Options o = parse(argc, argv);
        if (o.action == "intrude")
            intrude(o);
        else if (o.action == "publish")
            publish(o);
        else
            throw std::invalid_argument("unknown action '" + o.action + "'");
        return 0;
    } catch (const Refused& e) {
        std::printf("refused=%s\n", e.what());
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "trajswarm_security_probe: %s\n", e.what());
        return 2;
    }
}
