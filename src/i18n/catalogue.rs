//! The Brazilian Portuguese catalogue of problem details: each entry pairs the English
//! template of a message the server writes with its translation (see [`super::template`]
//! for the syntax).
//!
//! Placeholders carry what the message names as it is: field names and JSON pointers,
//! numbers, units, parameter values, ids, and the texts of the JSON parser. Where the
//! words around a value depend on it (a status, a kind of file), the translation chooses
//! them by the value instead of translating the value alone.
//!
//! An English template must match the message exactly as the code writes it; the API
//! tests produce a message for every entry and check that this entry is the one chosen
//! for it, so an entry whose message changed cannot stay unnoticed.

/// One message and its translation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// The template of the English message.
    pub en: &'static str,
    /// The template of its Brazilian Portuguese translation.
    pub pt_br: &'static str,
}

const fn entry(en: &'static str, pt_br: &'static str) -> Entry {
    Entry { en, pt_br }
}

/// Every translated message.
pub const PT_BR: &[Entry] = &[
    // ---- Field checks shared by every request --------------------------------------
    entry(
        "must be a finite number > 0, got {value}",
        "deve ser um número finito > 0; recebido {value}",
    ),
    entry(
        "must be a finite number >= 0, got {value}",
        "deve ser um número finito >= 0; recebido {value}",
    ),
    entry(
        "must be between {lo} and {hi}, got {value}",
        "deve estar entre {lo} e {hi}; recebido {value}",
    ),
    entry(
        "must be 1 to {max}, got {value}",
        "deve ser de 1 a {max}; recebido {value}",
    ),
    entry(
        "must be 1 to {max} characters",
        "deve ter de 1 a {max} caracteres",
    ),
    entry(
        "must be at most {max} characters",
        "deve ter no máximo {max} caracteres",
    ),
    entry("at most {max} tags", "no máximo {max} etiquetas"),
    entry(
        "tag keys must be 1 to {max} characters without ':'",
        "as chaves das etiquetas devem ter de 1 a {max} caracteres, sem ':'",
    ),
    entry(
        "tag values must be at most {max} characters",
        "os valores das etiquetas devem ter no máximo {max} caracteres",
    ),
    // ---- The JSON parser's words about a body of the wrong shape ---------------------
    entry("missing field `{field}`", "falta o campo `{field}`"),
    entry(
        "unknown field `{field}`, expected one of {expected}",
        "campo desconhecido `{field}`; os campos aceitos são {expected}",
    ),
    entry(
        "unknown field `{field}`, there are no fields",
        "campo desconhecido `{field}`: este objeto não tem campos",
    ),
    entry(
        "unknown variant `{value}`, expected one of {expected}",
        "valor desconhecido `{value}`; os valores aceitos são {expected}",
    ),
    entry(
        "unknown variant `{value}`, expected `{a}` or `{b}`",
        "valor desconhecido `{value}`; os valores aceitos são `{a}` e `{b}`",
    ),
    entry(
        "invalid type: string {value}, expected f64",
        "tipo inválido: o texto {value} no lugar de um número",
    ),
    entry(
        "invalid type: {found}, expected a JSON object of named fields",
        "tipo inválido: {found} no lugar de um objeto JSON de campos nomeados",
    ),
    entry(
        "invalid type: {found}, expected f64",
        "tipo inválido: {found} no lugar de um número",
    ),
    entry(
        "invalid type: {found}, expected a string",
        "tipo inválido: {found} no lugar de um texto",
    ),
    entry(
        "invalid type: {found}, expected {expected}",
        "tipo inválido: {found}; esperado {expected}",
    ),
    entry(
        "invalid value: {found}, expected usize",
        "valor inválido: {found}; esperado um número inteiro não negativo",
    ),
    entry(
        "invalid value: {found}, expected u32",
        "valor inválido: {found}; esperado um número inteiro não negativo",
    ),
    // ---- Bodies that are not JSON -----------------------------------------------------
    entry(
        "the body is not valid JSON: {reason}",
        "o corpo não é JSON válido: {reason}",
    ),
    entry(
        "the body is not valid JSON: EOF while parsing an object",
        "o corpo não é JSON válido: o texto termina no meio de um objeto",
    ),
    entry(
        "the body is not valid JSON: EOF while parsing a value",
        "o corpo não é JSON válido: o texto termina antes de um valor",
    ),
    entry(
        "the body is not valid JSON: expected value",
        "o corpo não é JSON válido: era esperado um valor",
    ),
    entry(
        "the body is not valid JSON: trailing characters",
        "o corpo não é JSON válido: há texto depois do fim do documento",
    ),
    entry(
        "the body is not valid JSON: expected `,` or `}}`",
        "o corpo não é JSON válido: era esperado `,` ou `}}`",
    ),
    entry(
        "the body is not valid JSON: trailing comma",
        "o corpo não é JSON válido: há uma vírgula sobrando",
    ),
    entry(
        "the body is not valid JSON: key must be a string",
        "o corpo não é JSON válido: o nome de um campo deve ser um texto entre aspas",
    ),
    entry(
        "the body is not valid JSON: control character (\\u0000-\\u001F) found while parsing a string",
        "o corpo não é JSON válido: um texto contém um caractere de controle (de \\u0000 a \\u001F)",
    ),
    entry(
        "the body is not valid JSON: number out of range",
        "o corpo não é JSON válido: número fora do intervalo de um double",
    ),
    entry(
        "metadata must be a JSON object",
        "metadata deve ser um objeto JSON",
    ),
    entry(
        "{field} must be a JSON object, e.g. {example} (or flat: {flat})",
        "{field} deve ser um objeto JSON, p. ex. {example} (ou em campos simples: {flat})",
    ),
    // ---- Simulations and their excitations --------------------------------------------
    entry(
        "duration_s × sample_rate_hz gives more than the {max} samples allowed per run",
        "duration_s × sample_rate_hz dá mais do que as {max} amostras permitidas por ensaio",
    ),
    entry(
        "a release sets the initial state itself: leave `initial` out",
        "uma soltura define o próprio estado inicial: omita `initial`",
    ),
    entry(
        "with no road input the bench starts at rest and stays there: give `initial` a non-zero z_s, z_u, v_s or v_u (e.g. {{\"z_s\": 0.01}}), or use a `release`",
        "sem excitação da pista a bancada parte do repouso e fica nele: dê a `initial` um z_s, z_u, v_s ou v_u diferente de zero (p. ex. {{\"z_s\": 0.01}}), ou use uma `release`",
    ),
    entry(
        "{f} Hz is at or above the Nyquist frequency {nyquist} Hz of the run: raise sample_rate_hz",
        "{f} Hz está na frequência de Nyquist {nyquist} Hz do ensaio ou acima dela: aumente sample_rate_hz",
    ),
    entry(
        "give either displacement_m or both from_height_m and rest_height_m, not both",
        "informe displacement_m ou então from_height_m e rest_height_m, não ambos",
    ),
    entry(
        "is required with from_height_m",
        "é obrigatório junto com from_height_m",
    ),
    entry(
        "is required with rest_height_m",
        "é obrigatório junto com rest_height_m",
    ),
    entry(
        "give from_height_m and rest_height_m (e.g. 0.55 and 0.37), or displacement_m",
        "informe from_height_m e rest_height_m (p. ex. 0.55 e 0.37), ou displacement_m",
    ),
    entry(
        "must be a finite height within ±{max} m, got {value}",
        "deve ser uma altura finita dentro de ±{max} m; recebido {value}",
    ),
    entry(
        "must have 2 to {max} points, got {n}",
        "deve ter de 2 a {max} pontos; recebidos {n}",
    ),
    entry(
        "has {n} values but t_s has {m}: they must pair up",
        "tem {n} valores, mas t_s tem {m}: eles devem formar pares",
    ),
    entry(
        "times must be finite and strictly increasing",
        "os tempos devem ser finitos e estritamente crescentes",
    ),
    entry(
        "must be an object with a `kind`",
        "deve ser um objeto com um `kind`",
    ),
    entry("must be a string", "deve ser um texto"),
    entry(
        "is required, one of: {kinds}",
        "é obrigatório, um destes: {kinds}",
    ),
    entry(
        "unknown kind `{kind}`, expected one of: {kinds}",
        "tipo `{kind}` desconhecido; os tipos aceitos são: {kinds}",
    ),
    entry(
        "with `lift: bench` both masses start {lift} mm up, stretching the tire past its {deflection} mm static deflection: a linear tire would pull on the road with {force} N at t = 0. Use `lift: body` (the body raised with the wheel in balance, as the paper's bench is released), or add `lift_off: true` to the parameters so that the tire may leave the road",
        "com `lift: bench` as duas massas começam {lift} mm acima, esticando o pneu além da sua deflexão estática de {deflection} mm: um pneu linear puxaria a pista com {force} N em t = 0. Use `lift: body` (a carroceria erguida com a roda em equilíbrio, como a bancada do artigo é solta), ou acrescente `lift_off: true` aos parâmetros para que o pneu possa deixar a pista",
    ),
    // ---- Uploads: what the parser says about the file ---------------------------------
    entry(
        "The file is empty. Export the data from Tracker (File > Export > Data) and upload that file.",
        "O arquivo está vazio. Exporte os dados do Tracker (Arquivo > Exportar > Dados) e envie esse arquivo.",
    ),
    entry(
        "The file has {size} bytes, more than the {max} bytes accepted. Export only the tracks and columns you need.",
        "O arquivo tem {size} bytes, mais do que os {max} bytes aceitos. Exporte só as trajetórias e colunas de que precisa.",
    ),
    entry(
        "This looks like {kind}, not a text export. Upload the .txt or .csv file written by Tracker's File > Export > Data.",
        "Isto não é uma exportação em texto: parece {kind|a gzip-compressed file:ser um arquivo compactado com gzip|a ZIP archive (or an .xlsx/.docx document):ser um arquivo ZIP (ou um documento .xlsx/.docx)|an empty ZIP archive:ser um arquivo ZIP vazio|a PNG image:ser uma imagem PNG|a PDF document:ser um documento PDF|a JPEG image:ser uma imagem JPEG|an old Office document (.xls/.doc):ser um documento antigo do Office (.xls/.doc)|a 7-Zip archive:ser um arquivo 7-Zip|a RAR archive:ser um arquivo RAR|binary data (it contains NUL bytes; UTF-16 text needs a byte-order mark):conter dados binários (há bytes NUL; um texto UTF-16 precisa de uma marca de ordem de bytes)|binary data (it contains control characters):conter dados binários (há caracteres de controle)}. Envie o arquivo .txt ou .csv gravado por Arquivo > Exportar > Dados do Tracker.",
    ),
    entry(
        "The file starts like {encoding} text but is damaged. Save it again as UTF-8 text, or export it again from Tracker.",
        "O arquivo começa como texto {encoding}, mas está danificado. Salve-o de novo como texto UTF-8 ou exporte-o de novo do Tracker.",
    ),
    entry(
        "Line {line} holds numbers but no column names were found above it. Copy or export the data with its header lines (the row starting with `t`).",
        "A linha {line} tem números, mas não há nomes de colunas acima dela. Copie ou exporte os dados com as linhas de cabeçalho (a linha que começa com `t`).",
    ),
    entry(
        "No data rows were found. Mark the points in Tracker before exporting, and check that the file contains the table, not just its headers.",
        "Nenhuma linha de dados foi encontrada. Marque os pontos no Tracker antes de exportar e verifique se o arquivo contém a tabela, e não só os cabeçalhos.",
    ),
    entry(
        "No data rows were found (the file has headers only). Mark the points in Tracker before exporting, and check that the file contains the table, not just its headers.",
        "Nenhuma linha de dados foi encontrada (o arquivo só tem cabeçalhos). Marque os pontos no Tracker antes de exportar e verifique se o arquivo contém a tabela, e não só os cabeçalhos.",
    ),
    entry(
        "No data rows were found ({rows} rows were read, none with a time and the tracked y). Mark the points in Tracker before exporting, and check that the file contains the table, not just its headers.",
        "Nenhuma linha de dados foi encontrada (foram lidas {rows} linhas, nenhuma com um tempo e o y rastreado). Marque os pontos no Tracker antes de exportar e verifique se o arquivo contém a tabela, e não só os cabeçalhos.",
    ),
    entry(
        "Line {line}, column {column}: the comma is used both between values and inside numbers, so the values cannot be told apart. In Tracker choose Tab or Semicolon as the delimiter and export again.",
        "Linha {line}, coluna {column}: a vírgula é usada tanto entre os valores quanto dentro dos números, então não dá para separar os valores. No Tracker escolha Tab ou Ponto e vírgula como delimitador e exporte de novo.",
    ),
    entry(
        "Line {line}, column {column}: `{token}` is not a number (the whole file must use one decimal separator, `.` or `,`). Fix or delete that cell, or export again from Tracker.",
        "Linha {line}, coluna {column}: `{token}` não é um número (o arquivo inteiro deve usar um só separador decimal, `.` ou `,`). Corrija ou apague essa célula, ou exporte de novo do Tracker.",
    ),
    entry(
        "Line {line}, column {column}: `{token}` is not a finite number. Leave missing values empty instead.",
        "Linha {line}, coluna {column}: `{token}` não é um número finito. Deixe vazios os valores que faltam.",
    ),
    entry(
        "Line {line}, column {column}: the value {value} (in SI units) is implausibly large. Check the calibration and the units in the header.",
        "Linha {line}, coluna {column}: o valor {value} (em unidades SI) é grande demais para ser plausível. Verifique a calibração e as unidades no cabeçalho.",
    ),
    entry(
        "Line {line}: time {current} s does not come after the previous time {previous} s. Upload the rows in frame order without duplicates.",
        "Linha {line}: o tempo {current} s não vem depois do tempo anterior, {previous} s. Envie as linhas na ordem dos quadros, sem repetições.",
    ),
    entry(
        "Only {found} usable data rows were found; at least {min} are needed. Mark more frames of the motion in Tracker.",
        "Só foram encontradas {found} linhas de dados utilizáveis; são necessárias pelo menos {min}. Marque mais quadros do movimento no Tracker.",
    ),
    entry(
        "Line {line}: the file has more than {max} data rows. Shorten the clip or export fewer frames.",
        "Linha {line}: o arquivo tem mais de {max} linhas de dados. Encurte o vídeo ou exporte menos quadros.",
    ),
    entry(
        "Line {line}: more than {max} columns. Export only the columns you need (t and y are enough).",
        "Linha {line}: mais de {max} colunas. Exporte só as colunas de que precisa (t e y bastam).",
    ),
    entry(
        "Line {line}, column {column}: this row has more values than there are column names. Check the header row or export again from Tracker.",
        "Linha {line}, coluna {column}: esta linha tem mais valores do que há nomes de colunas. Verifique a linha de cabeçalho ou exporte de novo do Tracker.",
    ),
    entry(
        "Line {line}: the column-name row must start with the time column `t`. Export again from Tracker with the time column included.",
        "Linha {line}: a linha dos nomes das colunas deve começar pela coluna de tempo `t`. Exporte de novo do Tracker incluindo a coluna de tempo.",
    ),
    entry(
        "Line {line}: track `{track}` has no `y` column (vertical position). Include y when exporting.",
        "Linha {line}: a trajetória `{track}` não tem coluna `y` (posição vertical). Inclua y ao exportar.",
    ),
    entry(
        "There is no track named `{track}` in the file. Tracks found: {tracks}.",
        "Não há no arquivo uma trajetória chamada `{track}`. Trajetórias encontradas: {tracks}.",
    ),
    entry(
        "The file has several tracks ({tracks}) and none is recognisably the sprung mass. Choose the track, or rename it in Tracker to `sprung` (and the wheel to `unsprung`).",
        "O arquivo tem várias trajetórias ({tracks}) e nenhuma é reconhecível como a massa suspensa. Escolha a trajetória, ou renomeie-a no Tracker para `sprung` (e a da roda para `unsprung`).",
    ),
    entry(
        "Line {line}, column {column}: the unit `{unit}` cannot be used for this column. Use m, cm or mm for lengths and s or ms for time.",
        "Linha {line}, coluna {column}: a unidade `{unit}` não serve para esta coluna. Use m, cm ou mm para comprimentos e s ou ms para o tempo.",
    ),
    entry(
        "column `{column}` of track `{track}` runs from {lo} to {hi} {unit}, more than a 1:10 bench moves (span over {span} m or beyond ±{reach} m) and no unit was stated; it looks like {likely}: choose that unit. State the unit (`units`, e.g. units={likely}), or send force=true to store the numbers as they are",
        "a coluna `{column}` da trajetória `{track}` vai de {lo} a {hi} {unit}, mais do que uma bancada 1:10 se move (amplitude acima de {span} m ou além de ±{reach} m), e nenhuma unidade foi informada; parece estar em {likely}: escolha essa unidade. Informe a unidade (`units`, p. ex. units={likely}) ou envie force=true para guardar os números como estão",
    ),
    entry(
        "column `{column}` of track `{track}` runs from {lo} to {hi} {unit}, more than a 1:10 bench moves (span over {span} m or beyond ±{reach} m) and no unit was stated; no length unit makes it fit; check the calibration. State the unit (`units`, e.g. units={fallback}), or send force=true to store the numbers as they are",
        "a coluna `{column}` da trajetória `{track}` vai de {lo} a {hi} {unit}, mais do que uma bancada 1:10 se move (amplitude acima de {span} m ou além de ±{reach} m), e nenhuma unidade foi informada; nenhuma unidade de comprimento a faz caber: verifique a calibração. Informe a unidade (`units`, p. ex. units={fallback}) ou envie force=true para guardar os números como estão",
    ),
    entry(
        "a free test has no cam speed: leave rpm out or set test to forced",
        "um ensaio livre não tem velocidade de came: omita rpm ou defina test como forced",
    ),
    entry(
        "must name a different track than sprung",
        "deve indicar uma trajetória diferente da de sprung",
    ),
    entry(
        "the multipart body has no `file` part",
        "o corpo multipart não tem a parte `file`",
    ),
    entry("copy must be true or false", "copy deve ser true ou false"),
    entry(
        "force must be true or false",
        "force deve ser true ou false",
    ),
    // ---- Fits, sweeps, design ----------------------------------------------------------
    entry(
        "run {id} is a {kind}, not an experiment",
        "o ensaio {id} é {kind|simulation:uma simulação}, não um experimento",
    ),
    entry(
        "list 1 to {max} parameters to fit",
        "liste de 1 a {max} parâmetros a ajustar",
    ),
    entry("`{name}` is listed twice", "`{name}` aparece duas vezes"),
    entry(
        "channels are `z_s` and `z_u`",
        "os canais são `z_s` e `z_u`",
    ),
    entry(
        "bounds apply to free parameters only",
        "limites valem só para os parâmetros livres",
    ),
    entry(
        "must be [lo, hi] with finite lo < hi",
        "deve ser [lo, hi] com lo < hi finitos",
    ),
    entry(
        "vary at least one parameter",
        "varie pelo menos um parâmetro",
    ),
    entry(
        "parameters that can vary: {names}",
        "os parâmetros que podem variar são: {names}",
    ),
    entry(
        "the grid has {points} points; at most {max} are allowed",
        "a grade tem {points} pontos; são permitidos no máximo {max}",
    ),
    entry("ask for at least one metric", "peça pelo menos uma métrica"),
    entry(
        "must be > 0 and at most {max}, got {value}",
        "deve ser > 0 e no máximo {max}; recebido {value}",
    ),
    entry(
        "the tire alone gives the body a lower frequency than the target: raise k_t or lower the target",
        "só o pneu já dá à carroceria uma frequência menor do que a desejada: aumente k_t ou diminua o alvo",
    ),
    // ---- Query parameters ---------------------------------------------------------------
    entry(
        "{parameter} must be {lo} to {hi}",
        "{parameter} deve ser de {lo} a {hi}",
    ),
    entry(
        "wait must be 0 to {max} seconds",
        "wait deve ser de 0 a {max} segundos",
    ),
    entry(
        "{parameter} must be {lo} to {hi} pixels",
        "{parameter} deve ser de {lo} a {hi} pixels",
    ),
    entry(
        "format must be `json` or `csv`",
        "format deve ser `json` ou `csv`",
    ),
    entry(
        "decimal must be `point` or `comma`",
        "decimal deve ser `point` ou `comma`",
    ),
    entry(
        "kind must be `simulation` or `experiment`",
        "kind deve ser `simulation` ou `experiment`",
    ),
    entry(
        "order must be `newest` or `oldest`",
        "order deve ser `newest` ou `oldest`",
    ),
    entry(
        "tag must be KEY:VALUE, e.g. group:3",
        "tag deve ser CHAVE:VALOR, p. ex. group:3",
    ),
    entry(
        "param must be NAME:MIN:MAX with NAME one of {names} and finite bounds, e.g. k_s:100:300",
        "param deve ser NOME:MIN:MAX, com NOME um destes: {names}, e limites finitos, p. ex. k_s:100:300",
    ),
    entry(
        "at most {max} `{parameter}` filters in one query",
        "no máximo {max} filtros `{parameter}` numa consulta",
    ),
    entry(
        "cursor is not one this server issued",
        "cursor não é um cursor emitido por este servidor",
    ),
    entry(
        "unknown query parameter `{parameter}`",
        "parâmetro de consulta `{parameter}` desconhecido",
    ),
    entry(
        "unknown parameter `{parameter}`; this route takes {names}",
        "parâmetro `{parameter}` desconhecido; esta rota aceita {names}",
    ),
    entry(
        "unknown parameter `{parameter}`; this route takes runs or tag",
        "parâmetro `{parameter}` desconhecido; esta rota aceita runs ou tag",
    ),
    entry("a positive whole number", "um número inteiro positivo"),
    entry(
        "Failed to deserialize query string: {reason}",
        "Não foi possível ler os parâmetros da consulta: {reason}",
    ),
    entry(
        "Failed to deserialize query string: {parameter}: unknown variant `{value}`, expected `{a}` or `{b}`",
        "Não foi possível ler os parâmetros da consulta: {parameter}: valor desconhecido `{value}`; os valores aceitos são `{a}` e `{b}`",
    ),
    entry(
        "unknown channel `{name}`; this run has: {channels}",
        "canal `{name}` desconhecido; este ensaio tem: {channels}",
    ),
    entry(
        "this run has no channel `{name}`; it has: {channels}",
        "este ensaio não tem o canal `{name}`; ele tem: {channels}",
    ),
    entry("unknown channel `{name}`", "canal `{name}` desconhecido"),
    entry(
        "{parameter} must be a finite time in seconds",
        "{parameter} deve ser um tempo finito em segundos",
    ),
    entry(
        "t_to must not be before t_from",
        "t_to não pode ser anterior a t_from",
    ),
    entry(
        "max_points must be {lo} to {hi}",
        "max_points deve estar entre {lo} e {hi}",
    ),
    entry(
        "the answer would hold {rows} rows of {channels} channels, more than the {limit} values one answer may hold; ask for max_points={fit} or less, a time window with t_from and t_to, or fewer channels",
        "a resposta teria {rows} linhas de {channels} canais, mais que os {limit} valores que uma resposta pode conter; peça max_points={fit} ou menos, uma janela de tempo com t_from e t_to, ou menos canais",
    ),
    entry(
        "runs is required: runs=ID,ID",
        "runs é obrigatório: runs=ID,ID",
    ),
    entry(
        "compare {lo} to {hi} runs, got {n}",
        "compare de {lo} a {hi} ensaios; recebidos {n}",
    ),
    entry(
        "the reference must be one of the compared runs",
        "a referência deve ser um dos ensaios comparados",
    ),
    entry(
        "give runs or tag, not both",
        "informe runs ou tag, não ambos",
    ),
    entry(
        "name the runs (runs=ID,ID) or their tags (tag=KEY:VALUE)",
        "indique os ensaios (runs=ID,ID) ou suas etiquetas (tag=CHAVE:VALOR)",
    ),
    entry(
        "no finished run the caller may read has these tags",
        "nenhum ensaio concluído que você pode ler tem estas etiquetas",
    ),
    // ---- Not found ------------------------------------------------------------------
    entry("no run with that id", "não há ensaio com esse id"),
    entry(
        "no experiment with that id",
        "não há experimento com esse id",
    ),
    entry("no job with that id", "não há tarefa com esse id"),
    entry("no fit with that id", "não há ajuste com esse id"),
    entry("no sweep with that id", "não há varredura com esse id"),
    entry("no course with that id", "não há disciplina com esse id"),
    entry("no token with that id", "não há token com esse id"),
    entry(
        "no set-password link with that id",
        "este link para definir a senha é desconhecido, já foi usado ou expirou",
    ),
    entry("no plot with that id", "não há gráfico com esse nome"),
    entry("no resource with that id", "não há recurso com esse id"),
    entry("no such route", "esta rota não existe"),
    entry(
        "this route does not take that method",
        "esta rota não aceita esse método",
    ),
    // ---- Signing in and credentials ---------------------------------------------------
    entry(
        "sign in, or send an API token",
        "entre com seu usuário, ou envie um token da API",
    ),
    entry(
        "the Authorization header must be `Bearer qc_…`",
        "o cabeçalho Authorization deve ser `Bearer qc_…`",
    ),
    entry(
        "that is not a quartercar API token (`qc_…`)",
        "isto não é um token da API do quartercar (`qc_…`)",
    ),
    entry("unknown API token", "token da API desconhecido"),
    entry(
        "this API token was revoked",
        "este token da API foi revogado",
    ),
    entry("this API token has expired", "este token da API expirou"),
    entry(
        "the session has ended: sign in again",
        "a sessão terminou: entre de novo",
    ),
    entry(
        "unknown username or wrong password",
        "usuário desconhecido ou senha errada",
    ),
    entry(
        "too many sign-in attempts: try again in {seconds} s",
        "tentativas de entrar demais: tente de novo em {seconds} s",
    ),
    entry(
        "a change carried by the session cookie must come from this server's own pages",
        "uma alteração levada pelo cookie da sessão deve vir das próprias páginas deste servidor",
    ),
    entry(
        "a change must come from this server's own pages or from a script, not from another site's page",
        "uma alteração deve vir das próprias páginas deste servidor ou de um script, não da página de outro site",
    ),
    entry(
        "signing in must come from this server's own pages",
        "o login deve ser feito pelas próprias páginas deste servidor",
    ),
    entry(
        "a password has at least {min} characters",
        "uma senha tem pelo menos {min} caracteres",
    ),
    entry(
        "a token's name has 1 to 100 characters",
        "o nome de um token tem de 1 a 100 caracteres",
    ),
    entry(
        "unknown scope `{scope}`; scopes: runs:read, runs:write, course:admin",
        "escopo `{scope}` desconhecido; os escopos são: runs:read, runs:write, course:admin",
    ),
    // ---- What the caller may not do ---------------------------------------------------
    entry(
        "this token lacks the `{scope}` scope",
        "este token não tem o escopo `{scope}`",
    ),
    entry(
        "you are in no team yet: ask your instructor to put you in one",
        "você ainda não está em nenhuma equipe: peça ao professor para incluir você em uma",
    ),
    entry(
        "the course's results are released: only staff change them now",
        "os resultados da disciplina foram liberados: agora só a equipe docente os altera",
    ),
    entry(
        "runs published by the course's staff are read-only",
        "os ensaios publicados pela equipe docente da disciplina são somente leitura",
    ),
    entry(
        "this run belongs to another team",
        "este ensaio pertence a outra equipe",
    ),
    entry(
        "only instructors may do this",
        "só professores podem fazer isto",
    ),
    entry(
        "only the course's staff may do this",
        "só a equipe docente da disciplina pode fazer isto",
    ),
    entry(
        "a team bench token cannot do this; sign in as a person",
        "um token de bancada de equipe não pode fazer isto; entre como uma pessoa",
    ),
    // ---- Rosters ----------------------------------------------------------------------
    entry(
        "the roster is not UTF-8 text",
        "a lista da turma não é um texto UTF-8",
    ),
    entry(
        "line {line}: the header is `username,name,team,role`",
        "linha {line}: o cabeçalho é `username,name,team,role`",
    ),
    entry(
        "line {line}: the roster names no one",
        "linha {line}: a lista da turma não tem ninguém",
    ),
    entry(
        "line {line}: {count} cells, not 4 (username,name,team,role)",
        "linha {line}: {count} células, e não 4 (username,name,team,role)",
    ),
    entry(
        "line {line}: {username} is on line {first} too",
        "linha {line}: {username} também está na linha {first}",
    ),
    entry(
        "line {line}: {username} is already enrolled in this course",
        "linha {line}: {username} já faz parte desta disciplina",
    ),
    // ---- Limits of the server ---------------------------------------------------------
    entry(
        "the request body is larger than the server accepts",
        "o corpo da requisição é maior do que o servidor aceita",
    ),
    entry(
        "the upload is larger than the server accepts",
        "o envio é maior do que o servidor aceita",
    ),
    entry(
        "send the body as application/json, not {media_type}",
        "envie o corpo como application/json, não {media_type}",
    ),
    entry(
        "send the body as application/json: the request has no Content-Type",
        "envie o corpo como application/json: a requisição não tem Content-Type",
    ),
    entry(
        "send the file as multipart/form-data (part `file`) or as a text/csv or text/plain body, not `{media_type}`",
        "envie o arquivo como multipart/form-data (parte `file`) ou como corpo text/csv ou text/plain, não `{media_type}`",
    ),
    entry(
        "send the roster as a text/csv body, not `{media_type}`",
        "envie a lista da turma como corpo text/csv, não `{media_type}`",
    ),
    entry(
        "{capacity} jobs are already waiting; retry shortly",
        "já há {capacity} tarefas esperando; tente de novo daqui a pouco",
    ),
    entry(
        "the database stayed locked; retry shortly",
        "o banco de dados continuou bloqueado; tente de novo daqui a pouco",
    ),
    entry(
        "the database cannot be reached: nothing was stored; retry shortly",
        "o banco de dados está fora de alcance: nada foi gravado; tente de novo daqui a pouco",
    ),
    entry(
        "the database went away while the request was being committed, so it may have been stored; repeat the request with the same Idempotency-Key to learn whether",
        "o banco de dados caiu enquanto a requisição era gravada, então ela pode ter sido gravada; repita a requisição com o mesmo Idempotency-Key para saber",
    ),
    entry(
        "this Idempotency-Key came before with another request; a new request needs a new key",
        "este Idempotency-Key já veio com outra requisição; uma requisição nova precisa de uma chave nova",
    ),
    entry(
        "Idempotency-Key must be one key of 1 to {max} visible ASCII characters",
        "Idempotency-Key deve ser uma só chave de 1 a {max} caracteres ASCII visíveis",
    ),
    entry(
        "the server failed to handle the request; it has been logged",
        "o servidor não conseguiu atender a requisição; a falha foi registrada",
    ),
    // ---- The server's own limits: its disk, its time, its host names -----------------
    entry(
        "the server's disk is full: nothing was stored; retry once space is freed",
        "o disco do servidor está cheio: nada foi gravado; tente de novo quando houver espaço livre",
    ),
    entry(
        "the server's disk is full: writes are refused until space is freed",
        "o disco do servidor está cheio: as gravações são recusadas até que haja espaço livre",
    ),
    entry(
        "the server did not answer within {seconds} s; retry, or ask for less at once",
        "o servidor não respondeu em {seconds} s; tente de novo ou peça menos de uma vez",
    ),
    entry(
        "the request body stopped arriving before it was complete (serve --body-timeout-seconds)",
        "o corpo da requisição parou de chegar antes de estar completo (serve --body-timeout-seconds)",
    ),
    entry(
        "the request line and headers did not arrive within {seconds} s of their first byte (serve --header-timeout-seconds)",
        "a linha de requisição e os cabeçalhos não chegaram em {seconds} s a partir do primeiro byte (serve --header-timeout-seconds)",
    ),
    entry(
        "the request line is longer than {limit} bytes: send long lists (of run ids, say) in the body of a POST where the route takes one",
        "a linha de requisição passa de {limit} bytes: envie listas longas (de ids de execuções, por exemplo) no corpo de um POST, onde a rota aceitar um",
    ),
    entry(
        "the request line and headers take more than {limit} bytes (serve --max-header-bytes)",
        "a linha de requisição e os cabeçalhos ocupam mais de {limit} bytes (serve --max-header-bytes)",
    ),
    entry(
        "the request has more than {limit} header fields",
        "a requisição tem mais de {limit} campos de cabeçalho",
    ),
    entry(
        "the request is not valid HTTP/1.1: its request line or a header field cannot be parsed",
        "a requisição não é HTTP/1.1 válido: a linha de requisição ou um campo de cabeçalho não pode ser interpretado",
    ),
    entry(
        "this server does not answer to the host name `{name}`: requests must name it by localhost, an IP address, or a name it was started with; if `{name}` is this server, start it with `--allowed-hosts {name}` (env QUARTERCAR_ALLOWED_HOSTS)",
        "este servidor não atende pelo nome `{name}`: as requisições devem chamá-lo de localhost, por um endereço IP ou por um nome com que ele foi iniciado; se `{name}` for este servidor, inicie-o com `--allowed-hosts {name}` (variável de ambiente QUARTERCAR_ALLOWED_HOSTS)",
    ),
    // ---- Conflicts ----------------------------------------------------------------------
    entry(
        "the run is {status}; samples exist once it has succeeded",
        "o ensaio {status|queued:está na fila|running:está em execução|failed:falhou|cancelled:foi cancelado}; as amostras só existem depois que ele for concluído",
    ),
    entry(
        "the sweep is {status}; its table exists once it has succeeded",
        "a varredura {status|queued:está na fila|running:está em execução|failed:falhou|cancelled:foi cancelada}; a tabela só existe depois que ela for concluída",
    ),
    entry(
        "the job has already {status}",
        "a tarefa já {status|succeeded:foi concluída|failed:falhou|cancelled:foi cancelada}",
    ),
    // ---- Why a job did not succeed (its `error` and `problem`) ---------------------------
    entry("cancelled by request", "cancelada a pedido"),
    entry(
        "the job's {budget} budget is exhausted: it needs at least {needed} {unit}, the limit is {limit}; the job was stopped. Ask for less (a shorter run, fewer free parameters, tighter bounds or better start values), or raise the limit with `serve {flag}`",
        "a tarefa esgotou sua cota de {budget|steps:passos|evaluations:avaliações|memory:memória|wall_time:tempo} e foi interrompida: ela precisa de pelo menos {needed} {unit|integrator steps:passos do integrador|model evaluations:avaliações do modelo|bytes:bytes|seconds:segundos}, e o limite é {limit}. Peça menos (uma simulação mais curta, menos parâmetros livres, limites mais estreitos ou valores iniciais melhores) ou aumente o limite com `serve {flag}`",
    ),
    entry(
        "the experiment of this fit is no longer stored",
        "o experimento deste ajuste não está mais armazenado",
    ),
    entry(
        "the fit no longer passes its checks",
        "o ajuste não passa mais nas verificações",
    ),
    entry(
        "the sweep no longer passes its checks",
        "a varredura não passa mais nas verificações",
    ),
    entry(
        "step size underflow at t = {t_s} s: the system is too stiff for the integrator",
        "o passo de integração ficou abaixo do arredondamento do tempo em t = {t_s} s: o \
         sistema é rígido demais para o integrador",
    ),
    entry(
        "more than {steps} integration steps: the system is too stiff for the integrator",
        "mais de {steps} passos de integração: o sistema é rígido demais para o integrador",
    ),
    entry(
        "the state became non-finite at t = {t_s} s",
        "o estado deixou de ser finito em t = {t_s} s",
    ),
    entry(
        "the simulation produced non-finite {channel} values: the parameters are beyond \
         double precision",
        "a simulação produziu valores não finitos de {channel}: os parâmetros estão além da \
         precisão dupla",
    ),
    entry(
        "the model cannot be simulated at the start values: choose others",
        "o modelo não pode ser simulado nos valores iniciais: escolha outros",
    ),
    entry(
        "the fitted model cannot be simulated",
        "o modelo ajustado não pode ser simulado",
    ),
    entry("internal error: {reason}", "erro interno: {reason}"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::i18n::template::Template;
    use std::collections::BTreeSet;

    #[test]
    fn every_entry_parses_and_both_languages_have_the_same_placeholders() {
        for entry in PT_BR {
            let en = Template::parse(entry.en).unwrap_or_else(|e| panic!("{}: {e}", entry.en));
            let pt =
                Template::parse(entry.pt_br).unwrap_or_else(|e| panic!("{}: {e}", entry.pt_br));
            assert!(
                !en.has_choices(),
                "an English template only matches: {}",
                entry.en
            );
            assert_eq!(en.names(), pt.names(), "{}", entry.en);
            assert_ne!(entry.en, entry.pt_br, "not translated: {}", entry.en);
        }
    }

    #[test]
    fn no_english_template_is_listed_twice() {
        let mut seen = BTreeSet::new();
        for entry in PT_BR {
            assert!(seen.insert(entry.en), "listed twice: {}", entry.en);
        }
    }

    #[test]
    fn choices_list_each_value_once() {
        for entry in PT_BR {
            let pt = Template::parse(entry.pt_br).expect("parses");
            for name in pt.names() {
                let keys = pt.choice_keys(name);
                let unique: BTreeSet<&str> = keys.iter().copied().collect();
                assert_eq!(unique.len(), keys.len(), "{}", entry.pt_br);
            }
        }
    }
}
