# de_util: small vectors and matrices, the counter-based random generator, quantiles, and
# write-then-rename. May depend on: the C++ standard library only.
de_library(de_util SOURCES atomic_file.cpp)
