# The daemon's SQLite store.  The migration files of schema/migrations are
# compiled into the library (hc_embed_files generates a C table from them),
# so a hertzchaind binary always carries exactly the SQL it was built with;
# HC_SOURCE_SCHEMA_DIR / HC_INSTALL_SCHEMA_DIR are not read at run time.
# New migrations: add NNNN_name.sql to schema/migrations AND to the list
# below (numbers must run 1, 2, 3… or the build fails).
hc_migration_files = files(
  '../../schema/migrations/0001_init.sql',
  '../../schema/migrations/0002_sweeps.sql',
  '../../schema/migrations/0003_chunk_format.sql',
  '../../schema/migrations/0004_storage.sql',
  '../../schema/migrations/0005_executor.sql',
  '../../schema/migrations/0006_replicas.sql',
  '../../schema/migrations/0007_derived.sql',
  '../../schema/migrations/0008_replica_heirs.sql',
  '../../schema/migrations/0009_coarse_summary.sql',
)

hc_migrations_c = custom_target('hc_migrations_c',
  input : hc_migration_files,
  output : 'migrations.c',
  command : [hc_embed_files, '--numbered', '@OUTPUT@', 'hc__migrations', '.sql', '@INPUT@'])

# The online backup (`hertzchaind backup`, SQLite's backup API).
hc_store_backup_src = files('backup.c')

hc_store_lib = static_library('hc_store', hc_store_backup_src,
  files('db.c', 'users.c', 'jobs_table.c', 'derived.c', 'chunks.c', 'chunk_codec.c',
        'replicas.c',
        'decimate.c', 'sweeps.c', 'usage.c', 'executor.c'), hc_migrations_c,
  include_directories : inc,
  dependencies : [sqlite_dep, zstd_dep, thread_dep, m_dep, hc_common_dep, hc_engine_dep])

hc_store_dep = declare_dependency(link_with : hc_store_lib,
  include_directories : inc,
  dependencies : [sqlite_dep, zstd_dep, thread_dep, m_dep, hc_common_dep, hc_engine_dep])
