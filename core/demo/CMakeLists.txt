# de_demo: the built-in scenes (straight tube, helix, torus, a DE-like population), so core can
# be tested and shown without approx/. May depend on: de_geometry, de_util, nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)
de_library(de_demo SOURCES demo_scenes.cpp USES de_geometry PRIVATE nlohmann_json::nlohmann_json)
