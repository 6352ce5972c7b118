# pkm_config_loader: the one configuration loader — protobuf text format with errors as
# "file:line:column: what was expected" (scenario, graph and robot files).
pkm_add_library(pkm_config_loader
  SOURCES src/text_proto.cc
  PUBLIC_DEPS protobuf::libprotobuf)
