#pragma once

// iceoryx glue shared by the pipeline threads: the RouDi check that replaces iceoryx's own
// 60-second wait-then-abort (../shared/reference/ipc.md 1.4), runtime start, service names and
// queue policies.

#include <string>

#include "iceoryx_posh/capro/service_description.hpp"
#include "iceoryx_posh/popo/publisher_options.hpp"
#include "iceoryx_posh/popo/subscriber_options.hpp"

#include "daemon/daemon_options.h"
#include "shared/core/status.h"

namespace longmap::daemon {

// True when RouDi answers on its unix datagram socket: connect() succeeds only with a live
// listener, so a socket file left behind by a killed RouDi reads as absent (ECONNREFUSED).
bool RoudiReachable(const std::string& socket_path);
// Polls RoudiReachable until wait_timeout_s; the error names the socket and how to start RouDi.
core::Status WaitForRoudi(const RoudiOptions& options);
// iox::runtime::PoshRuntime::initRuntime; only after WaitForRoudi succeeded (it would block).
void InitIceoryxRuntime(const std::string& name);

iox::capro::ServiceDescription Service(const std::string& service, const char* instance);

// block: the publisher waits for a full subscriber queue (replay at rate 0: nothing is dropped,
// the sensor is paced by the pipeline); else the oldest sample is discarded.
iox::popo::PublisherOptions MakePublisherOptions(bool block);
iox::popo::SubscriberOptions MakeSubscriberOptions(int queue_capacity, bool block);

}  // namespace longmap::daemon
