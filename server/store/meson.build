hc_store_dep = declare_dependency(dependencies : [sqlite_dep])
