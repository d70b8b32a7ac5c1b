-- Each fact stored once. A simulation job's spec repeated its run's parameters,
-- excitation, initial state and grid; the run row holds them, so the spec keeps only the
-- job's kind. Fit and sweep specs gain the same `kind` tag, and a fit finds its experiment
-- by the run id its request names rather than by a copied internal sequence number.
-- `runs.offset_m` repeated what a release's excitation says (its rest height).
update jobs set spec = '{"kind":"simulation"}' where kind = 'simulation';
update jobs set spec = json_remove(json_set(spec, '$.kind', 'fit'), '$.experiment_seq')
    where kind = 'fit';
update jobs set spec = json_set(spec, '$.kind', 'sweep') where kind = 'sweep';
alter table runs drop column offset_m;
