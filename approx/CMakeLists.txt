# approx: the data upstream of the renderer, bottom to top: scalar fields (field), DE extraction
# by gradient trajectories (extract, over the ranks of comm), the paper's approximation (fit), then the tools.
add_subdirectory(comm)
add_subdirectory(field)
add_subdirectory(extract)
add_subdirectory(fit)
add_subdirectory(tools)
