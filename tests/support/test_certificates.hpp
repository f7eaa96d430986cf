#pragma once
/// Test support: the throw-away CA and certificates of scripts/make-test-cert (with --bad: an
/// expired one, one for another host, one from another CA), made once per test process.

#include <string>

namespace fluidcast::testing {

/// The folder holding ca.pem, server.pem/.key, client.pem/.key, expired.pem/.key,
/// wrong-host.pem/.key, other-ca.pem, other-ca-server.pem/.key. Fails the test (and returns an
/// empty string) when the script does not run.
std::string test_certificates();

}  // namespace fluidcast::testing
