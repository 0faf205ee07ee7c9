hc_http_dep = declare_dependency(dependencies : [mhd_dep])
