# Unit tests are cmocka programs speaking TAP; end-to-end tests start the
# real daemon on a loopback port with a real SQLite file.
cmocka_env = ['CMOCKA_MESSAGE_OUTPUT=TAP']
python3 = find_program('/usr/bin/python3', 'python3', required : false)

subdir('lib')        # small shared helpers for the C tests
subdir('engine')
subdir('spec')
subdir('analysis')
subdir('sweep')
subdir('daemon')
subdir('fault')      # injected I/O faults and allocation failures
subdir('client')
subdir('python')     # the Python client against the real daemon
subdir('install')    # what meson install puts in a prefix works from there
subdir('web')
subdir('slurm')      # the Slurm executor against a real one-node cluster
subdir('bench')
