# recon-table: the §7.2 validation table (V1 CC, V1 NULISS, V1 NULISSmod, V2 on the unit cube and
# decimated-knight) printed as markdown.
add_executable(recon-table recon_table.cpp)
target_link_libraries(recon-table PRIVATE fires_geometry fires_args nlohmann_json::nlohmann_json)
