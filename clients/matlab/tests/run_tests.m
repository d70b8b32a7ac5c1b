function failures = run_tests()
% RUN_TESTS  Tests of the MATLAB/Octave client against a running server.
%   FAILURES = RUN_TESTS() runs every test and returns how many failed.
%   The server is at env QUARTERCAR_URL and the instructor token of a
%   fresh class database is in env QUARTERCAR_TOKEN; clients/matlab/ci.sh
%   starts such a server. Each test prints PASS or FAIL with the reason.
  here = fileparts(mfilename('fullpath'));
  addpath(fileparts(here));
  root = fileparts(fileparts(fileparts(here)));
  fixtures = fullfile(root, 'tests', 'fixtures', 'tracker');
  if isempty(getenv('QUARTERCAR_URL')) || isempty(getenv('QUARTERCAR_TOKEN'))
    error('run_tests: set QUARTERCAR_URL and QUARTERCAR_TOKEN (see ci.sh)');
  end

  ctx = struct();
  ctx.fixtures = fixtures;
  ctx.bench = struct('m_s', 1.6, 'm_u', 0.6, 'k_s', 200, 'c_s', 8, 'k_t', 10000);
  ctx.release = struct('kind', 'release', 'displacement_m', 0.05);

  tests = {
    'simulate the Table 1 release test', @test_simulate
    'upload the tab-separated Tracker export', @test_upload_tab
    'upload the comma-decimal Tracker export', @test_upload_comma
    'the same bytes again are a duplicate', @test_duplicate
    'tags with spaces, & and : survive the query', @test_tag_encoding
    'read samples by channel name', @test_samples_by_name
    'gaps in a track become NaN', @test_gaps_nan
    'compare a track with the model', @test_compare
    'fit k_s, c_s and friction to the track', @test_fit
    'a bad request raises quartercar:<code>', @test_bad_request
    'an unknown run raises quartercar:not_found', @test_not_found
    'a missing token raises quartercar:unauthenticated', @test_missing_token
    'an unreachable server raises quartercar:connection', @test_connection
    'one Idempotency-Key names one run', @test_same_key
    'a submission whose answer was lost is queued once', @test_lost_answer
  };
  failures = 0;
  state = struct();
  for k = 1:size(tests, 1)
    name = tests{k, 1};
    started = tic;
    try
      state = tests{k, 2}(ctx, state);
      fprintf('PASS  %-52s %5.1f s\n', name, toc(started));
    catch err
      failures = failures + 1;
      fprintf('FAIL  %-52s %5.1f s\n      %s\n', name, toc(started), ...
              strrep(err.message, sprintf('\n'), sprintf('\n      ')));
    end
  end
  fprintf('%d of %d tests passed (HTTP via %s)\n', size(tests, 1) - failures, ...
          size(tests, 1), transport());
end

function name = transport()
  name = getenv('QUARTERCAR_HTTP');
  if isempty(name)
    if usejava('jvm'), name = 'java'; else, name = 'curl'; end
  end
end

% ---- checks -------------------------------------------------------------

function check(ok, varargin)
  if ~ok
    error('check:failed', varargin{:});
  end
end

function err = expect_error(fn, identifier)
  err = [];
  try
    fn();
  catch caught
    err = caught;
  end
  check(~isempty(err), 'expected an error %s, got none', identifier);
  check(strcmp(err.identifier, identifier), 'expected identifier %s, got "%s": %s', ...
        identifier, err.identifier, err.message);
end

function check_in(value, lo, hi, what)
  check(isnumeric(value) && isscalar(value) && value >= lo && value <= hi, ...
        '%s = %s, expected %g..%g', what, mat2str(value), lo, hi);
end

function f = natural_frequency(run)
  check(isfield(run, 'analysis') && isstruct(run.analysis) && ...
        isfield(run.analysis, 'z_s') && isfield(run.analysis.z_s, 'free') && ...
        isstruct(run.analysis.z_s.free), 'run %s has no free-vibration analysis of z_s', run.id);
  f = run.analysis.z_s.free.natural_frequency_hz;
end

function n = runs_tagged(value)
  page = qc_api('', 'GET', ['/api/v1/runs?limit=100&tag=octave:' value]);
  n = numel(page.runs);
end

function request = tagged_release(ctx, value)
  request = struct('name', ['keyed ' value], 'params', ctx.bench, ...
                   'excitation', ctx.release, 'duration_s', 1, 'sample_rate_hz', 100, ...
                   'tags', struct('octave', value));
end

% ---- tests ----------------------------------------------------------------

function state = test_simulate(ctx, state)
  run = qc_simulate('', ctx.bench, ctx.release, 5, 200);
  check(strcmp(run.kind, 'simulation') && strcmp(run.status, 'succeeded'), ...
        'kind %s, status %s', run.kind, run.status);
  s = run.samples;
  for name = {'t', 'z_s', 'z_u', 'z_r'}
    check(isfield(s, name{1}), 'no channel %s', name{1});
    check(iscolumn(s.(name{1})) && numel(s.(name{1})) == 1001, ...
          'channel %s has size %s, expected 1001x1', name{1}, mat2str(size(s.(name{1}))));
  end
  check(numel(s.t) == run.n_samples, 'n_samples %d but %d samples', run.n_samples, numel(s.t));
  check(abs(s.t(end) - 5) < 1e-9 && abs(s.t(2) - s.t(1) - 0.005) < 1e-9, 'time grid wrong');
  check(abs(s.z_s(1) - 0.05) < 1e-6, 'z_s starts at %g, expected the 0.05 m release', s.z_s(1));
  check(max(s.z_s) - min(s.z_s) > 0.05, 'z_s hardly moves: range %g m', max(s.z_s) - min(s.z_s));
  check(min(s.z_s) < -0.01, 'z_s never overshoots below equilibrium (min %g)', min(s.z_s));
  check(abs(s.z_s(end)) < 1e-3, 'z_s has not decayed after 5 s (%g m)', s.z_s(end));
  check_in(run.analysis.modal.body.f_natural_hz, 1.5, 2.5, 'modal body frequency [Hz]');
  state.model = run;
end

function state = test_upload_tab(ctx, state)
  path = fullfile(ctx.fixtures, 'sample_tracker_tab.txt');
  meta = struct('name', 'tab export', 'test', 'free', 'tags', struct('group', '3', 'load_kg', 2));
  run = qc_upload('', path, meta);
  check(strcmp(run.kind, 'experiment'), 'kind %s', run.kind);
  check(strcmp(run.name, 'tab export'), 'name "%s"', run.name);
  check(isfield(run.tags, 'group') && strcmp(run.tags.group, '3'), 'tag group lost');
  check(isfield(run.tags, 'load_kg') && strcmp(run.tags.load_kg, '2'), 'tag load_kg lost');
  check_in(natural_frequency(run), 1.5, 2.5, 'natural frequency [Hz]');
  state.tab = run;
end

function state = test_upload_comma(ctx, state)
  path = fullfile(ctx.fixtures, 'sample_tracker_comma_decimal.csv');
  run = qc_upload('', path, struct('test', 'free'));
  check(strcmp(run.name, 'sample_tracker_comma_decimal'), ...
        'name "%s", expected the file name without extension', run.name);
  f = natural_frequency(run);
  check_in(f, 1.5, 2.5, 'natural frequency [Hz]');
  f_tab = natural_frequency(state.tab);
  check(abs(f - f_tab) < 0.02 * f_tab, ...
        'the two exports of one release differ: %g Hz and %g Hz', f, f_tab);
  state.comma = run;
end

function state = test_duplicate(ctx, state)
  path = fullfile(ctx.fixtures, 'sample_tracker_tab.txt');
  again = qc_upload('', path, struct('test', 'free'));
  check(again.duplicate, 'the same file again is not reported as a duplicate');
  check(strcmp(again.id, state.tab.id), 'the duplicate is %s, not the stored %s', again.id, state.tab.id);
  copy = qc_upload('', path, struct('test', 'free', 'copy', true));
  check(~copy.duplicate && ~strcmp(copy.id, state.tab.id), 'copy = true did not store a new run');
end

function state = test_tag_encoding(ctx, state)
  path = fullfile(ctx.fixtures, 'sample_tracker_tab.txt');
  label = 'spring 2 & damper: oil=thin';
  run = qc_upload('', path, struct('name', 'a/b?c#d', 'copy', true, 'tags', struct('setup', label)));
  check(strcmp(run.name, 'a/b?c#d'), 'name came back as "%s"', run.name);
  check(isfield(run.tags, 'setup') && strcmp(run.tags.setup, label), ...
        'tag came back as "%s"', disp_value(run.tags));
end

function s = disp_value(x)
  s = strtrim(evalc('disp(x)'));
end

function state = test_samples_by_name(ctx, state)
  id = state.tab.id;
  s = qc_samples('', id, {'t', 'z_s'});
  names = sort(fieldnames(s));
  check(isequal(names, {'t'; 'z_s'}), 'channels %s, expected t and z_s', strjoin(names', ','));
  check(iscolumn(s.t) && iscolumn(s.z_s) && numel(s.t) == state.tab.n_samples && ...
        numel(s.z_s) == numel(s.t), 'sizes %s and %s for %d samples', ...
        mat2str(size(s.t)), mat2str(size(s.z_s)), state.tab.n_samples);
  check(all(diff(s.t) > 0), 'time does not increase');
  check(abs(s.z_s(1) - 0.55) < 1e-9, 'first z_s %g, expected 0.55 from the file', s.z_s(1));
  s2 = qc_samples('', id, 'z_s');
  check(isequal(fieldnames(s2), {'z_s'}) && isequal(s2.z_s, s.z_s), 'text channel list differs');
  err = expect_error(@() qc_samples('', id, {'z_u'}), 'quartercar:invalid_parameters');
  check(~isempty(strfind(err.message, 'HTTP 422')) && ~isempty(strfind(err.message, 'parameter channels')), ...
        'status or parameter missing from "%s"', err.message);
end

function state = test_gaps_nan(ctx, state)
  path = fullfile(ctx.fixtures, 'export_two_tracks_unsprung_gaps.txt');
  run = qc_upload('', path, struct('test', 'free'));
  s = qc_samples('', run.id, {'t', 'z_s', 'z_u'});
  check(isfield(s, 'z_u') && isnumeric(s.z_u) && numel(s.z_u) == numel(s.t), 'z_u not a full column');
  check(any(isnan(s.z_u)), 'no NaN in z_u although the track has gaps');
  check(~all(isnan(s.z_u)), 'z_u is all NaN');
  check(~any(isnan(s.t)), 'NaN in t');
end

function state = test_compare(ctx, state)
  cmp = qc_compare('', {state.tab.id, state.model.id});
  check(strcmp(cmp.reference, state.tab.id), 'reference %s, expected the first run', cmp.reference);
  check(strcmp(cmp.channel, 'z_s'), 'channel %s', cmp.channel);
  runs = cmp.runs;
  if iscell(runs), n = numel(runs); else, n = numel(runs); end
  check(n == 2, '%d runs in the comparison, expected 2', n);
  if iscell(runs), second = runs{2}; else, second = runs(2); end
  check(strcmp(second.kind, 'simulation'), 'second run kind %s', second.kind);
  check(isfield(second, 'differences') && isfield(second.differences, 'frequency_hz'), ...
        'no frequency difference for the model');
  err = expect_error(@() qc_compare('', {state.tab.id}), 'quartercar:invalid_parameters');
  check(~isempty(strfind(err.message, 'HTTP 422')) && ~isempty(strfind(err.message, 'parameter runs')), ...
        'status or parameter missing from "%s"', err.message);
end

function state = test_fit(ctx, state)
  fit = qc_fit('', state.tab.id, ctx.bench, {'k_s', 'c_s', 'f_c_s'});
  check(strcmp(fit.status, 'succeeded'), 'fit status %s', fit.status);
  r = fit.result.fit;
  check(isequal(sort(r.names(:))', sort({'k_s', 'c_s', 'f_c_s'})), 'fitted names differ');
  check_in(r.estimates.k_s.value, 100, 400, 'fitted k_s [N/m]');
  check_in(r.estimates.c_s.value, 0, 30, 'fitted c_s [N*s/m]');
  check(r.rms_after_m <= r.rms_before_m, 'rms grew: %g -> %g', r.rms_before_m, r.rms_after_m);
  fitted = qc_samples('', fit.result.fitted_run, {'t', 'z_s'});
  check(numel(fitted.t) > 10, 'fitted run has %d samples', numel(fitted.t));
end

function state = test_bad_request(ctx, state)
  bad = ctx.bench;
  bad.m_s = -1.6;
  err = expect_error(@() qc_simulate('', bad, ctx.release, 5, 200), 'quartercar:invalid_parameters');
  for part = {'422', 'invalid_parameters', 'm_s', 'pointer /params/m_s'}
    check(~isempty(strfind(err.message, part{1})), '"%s" missing from "%s"', part{1}, err.message);
  end
  err = expect_error(@() qc_fit('', state.tab.id, ctx.bench, {'k_s', 'spring_rate'}), ...
                     'quartercar:invalid_parameters');
  check(~isempty(strfind(err.message, 'pointer /free/1')), 'pointer missing from "%s"', err.message);
end

function state = test_not_found(ctx, state)
  err = expect_error(@() qc_samples('', 'no-such-run'), 'quartercar:not_found');
  check(~isempty(strfind(err.message, '404')), 'status missing from "%s"', err.message);
end

function state = test_missing_token(ctx, state)
  saved = getenv('QUARTERCAR_TOKEN');
  setenv('QUARTERCAR_TOKEN', '');
  try
    err = expect_error(@() qc_samples('', state.tab.id), 'quartercar:unauthenticated');
    check(~isempty(strfind(err.message, '401')), 'status missing from "%s"', err.message);
    % the token as the last argument is used when the environment has none
    s = qc_samples('', state.tab.id, {'t'}, saved);
    check(numel(s.t) == state.tab.n_samples, 'token argument not used');
    expect_error(@() qc_samples('', state.tab.id, {'t'}, 'qc_not_a_real_token'), ...
                 'quartercar:unauthenticated');
  catch err
    setenv('QUARTERCAR_TOKEN', saved);
    rethrow(err);
  end
  setenv('QUARTERCAR_TOKEN', saved);
end

function state = test_connection(ctx, state)
  % port 9 (discard) on the loopback: nothing listens there
  expect_error(@() qc_samples('http://127.0.0.1:9', 'x'), 'quartercar:connection');
end

function state = test_same_key(ctx, state)
  value = sprintf('same-key-%d', round(rem(now, 1) * 1e9));
  request = tagged_release(ctx, value);
  key = ['octave-' value];
  first = qc_api('', 'POST', '/api/v1/simulations?wait=30', request, '', key);
  again = qc_api('', 'POST', '/api/v1/simulations?wait=30', request, '', key);
  check(strcmp(first.id, again.id), 'the repetition made run %s after %s', again.id, first.id);
  other = qc_api('', 'POST', '/api/v1/simulations?wait=30', request, '', [key '-2']);
  check(~strcmp(other.id, first.id), 'another key named the same run');
  % Without a key of the script's own, each call is a new submission.
  fresh = qc_api('', 'POST', '/api/v1/simulations?wait=30', request);
  check(~any(strcmp(fresh.id, {first.id, other.id})), 'a call without a key reused a run');
  check(runs_tagged(value) == 3, '%d runs tagged %s, expected 3', runs_tagged(value), value);
  err = expect_error(@() qc_api('', 'POST', '/api/v1/simulations', ...
                                 tagged_release(ctx, [value '-changed']), '', key), ...
                     'quartercar:idempotency_key_reused');
  check(~isempty(strfind(err.message, 'Idempotency-Key')), 'message: %s', err.message);
end

function state = test_lost_answer(ctx, state)
  relay = getenv('QUARTERCAR_RELAY_URL');
  check(~isempty(relay), 'QUARTERCAR_RELAY_URL is not set (ci.sh starts the relay)');
  value = sprintf('lost-%d', round(rem(now, 1) * 1e9));
  % The relay passes the first request on, waits for the server's answer and
  % throws it away: the client must send it again, under the same key.
  run = qc_api(relay, 'POST', '/api/v1/simulations?wait=30', tagged_release(ctx, value));
  check(strcmp(run.name, ['keyed ' value]), 'answered run "%s"', run.name);
  check(runs_tagged(value) == 1, '%d runs tagged %s after the lost answer, expected 1', ...
        runs_tagged(value), value);
end

