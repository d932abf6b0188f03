#include <iostream>

#include "server/app/commands.hpp"

namespace shakelab::server {

int run_token_create(const TokenOptions&) {
  std::cerr << "token create: not available yet\n";
  return 2;
}

}  // namespace shakelab::server
