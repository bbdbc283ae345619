# Link dependencies of the master core beyond milabot_protocol: the nanopb-generated schema and
# mbedTLS (HMAC-SHA256 for the host-protocol authentication; Debian libmbedtls-dev natively,
# ESP-IDF's own mbedTLS on the board).
find_library(MILABOT_MBEDCRYPTO_LIB mbedcrypto REQUIRED)
target_link_libraries(milabot_master_wifi_core PUBLIC milabot_proto ${MILABOT_MBEDCRYPTO_LIB})
target_compile_definitions(milabot_master_wifi_core PUBLIC MILABOT_HAVE_MBEDTLS=1)
