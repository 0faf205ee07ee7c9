hc_analysis_dep = declare_dependency(dependencies : [hc_engine_dep, gsl_dep, fftw_dep])
