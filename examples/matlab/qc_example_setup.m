function [client_dir, fixtures] = qc_example_setup()
% QC_EXAMPLE_SETUP  Put the client on the path for the lab examples.
%   [CLIENT_DIR, FIXTURES] = QC_EXAMPLE_SETUP() adds clients/matlab of this
%   repository to the path and returns it with the folder of the sample
%   Tracker exports (tests/fixtures/tracker). The server address and token
%   come from env QUARTERCAR_URL and QUARTERCAR_TOKEN, as for every qc_*
%   function (default address http://127.0.0.1:8080).
  here = fileparts(mfilename('fullpath'));
  root = fileparts(fileparts(here));
  client_dir = fullfile(root, 'clients', 'matlab');
  addpath(client_dir);
  fixtures = fullfile(root, 'tests', 'fixtures', 'tracker');
  if exist('OCTAVE_VERSION', 'builtin')
    warning('off', 'Octave:gnuplot-graphics');
  end
end
