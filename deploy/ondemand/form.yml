---
# The site's administrator sets cluster, de_server (where the build lives, e.g. the bin/ of
# deploy/run.sh's build), de_web and de_vendor (the page, and the web-vendor/ folder
# deploy/setup.sh fills) and ondemand_host (this portal's host name, which the page's WebSocket
# goes through) once; users choose the rest.
cluster: "cluster"
attributes:
  data_folder:
    label: "Folder of .dee files"
    help: "Every .dee file in it is a data set."
    value: ""
  num_cores:
    widget: "number_field"
    label: "Cores"
    value: 4
    min: 1
    max: 64
  bc_num_hours:
    value: 2
  de_server:
    widget: "hidden_field"
    value: "/opt/de-server/bin/de-server"
  de_web:
    widget: "hidden_field"
    value: "/opt/de-server/web"
  de_vendor:
    widget: "hidden_field"
    value: "/opt/de-server/web-vendor"
  ondemand_host:
    widget: "hidden_field"
    value: "ondemand.example.org"
form:
  - data_folder
  - num_cores
  - bc_num_hours
  - de_server
  - de_web
  - de_vendor
  - ondemand_host
