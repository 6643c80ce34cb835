---
name: Dissipation elements
category: Interactive Apps
subcategory: Visualization
role: batch_connect
description: |
  Explore the dissipation-element geometry of a turbulent scalar field: de-server renders the
  compact approximations (.dee files) on a compute node, and the page streams the view through
  OnDemand's proxy. Pick the folder of .dee files, the cores and the hours.
