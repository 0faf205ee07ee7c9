hc_jobs_dep = declare_dependency(dependencies : [thread_dep])
