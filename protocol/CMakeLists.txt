# protocol: the contracts of the service. The specs are the .md, .yaml and .json files here;
# cpp/ is their C++ side, python/ the Python client.
add_subdirectory(cpp)
