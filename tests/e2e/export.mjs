// The e2e checks of the exports (issue 18, docs/api.md "Export"): the dashboard's download links
// (a match's strikes, the history's matches, a session's balls) point at ?format=csv, and what
// they fetch is CSV with a header and a row a strike (or ball). Each function takes `t`, the
// runner's helpers (as in wrist.mjs): { check, api, server }.

// RFC 4180 records (quoted fields may hold commas, quotes and line breaks).
export function readCsv(text) {
  const records = [];
  let record = [];
  let field = '';
  let quoted = false;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { field += '"'; i++; } else if (c === '"') quoted = false; else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') { record.push(field); field = ''; } else if (c === '\r' && text[i + 1] === '\n') {
      record.push(field); records.push(record); record = []; field = ''; i++;
    } else field += c;
  }
  return records;
}

// Fetches a download link's CSV: { status, type, records }.
async function fetchLink(t, page, selector) {
  const href = await page.getAttribute(selector, 'href');
  t.check(href && /[?&]format=csv(&|$)/.test(href), `${selector}: no ?format=csv link (${href})`);
  t.check(await page.getAttribute(selector, 'download') !== null, `${selector}: not a download link`);
  const res = await fetch(new URL(href, t.server.base + '/'));
  return { status: res.status, type: res.headers.get('content-type'), records: readCsv(await res.text()) };
}

// On a loaded match page: "Download strikes (CSV)" gives a header and a row per robot strike.
export async function checkStrikesCsv(t, page, matchId) {
  const csv = await fetchLink(t, page, '#match-strikes-csv');
  t.check(csv.status === 200 && /^text\/csv/.test(csv.type), `strikes CSV: ${csv.status} ${csv.type}`);
  const rallies = await t.api(t.server.base, 'GET', `/api/matches/${encodeURIComponent(matchId)}/rallies?page_size=200`);
  const strikes = rallies.json.rallies.reduce((n, r) => n + r.strikes.length, 0);
  const header = csv.records[0] || [];
  t.check(header[0] === 'rally' && header.includes('world_landing_x'), `strikes CSV header: ${header}`);
  t.check(csv.records.length === strikes + 1, `strikes CSV has ${csv.records.length - 1} rows, the match ${strikes} strikes`);
  t.check(csv.records.every((r) => r.length === header.length), 'a strikes CSV row has a different length');
}

// On the history page: "Download matches (CSV)", one row per match the filters keep.
export async function checkMatchesCsv(t, page) {
  const csv = await fetchLink(t, page, '#history-csv');
  const list = await t.api(t.server.base, 'GET', '/api/matches?page_size=200');
  t.check(csv.status === 200 && csv.records[0][0] === 'id', `matches CSV: ${csv.status} ${csv.records[0]}`);
  t.check(csv.records.length === list.json.matches.length + 1, `matches CSV has ${csv.records.length - 1} rows`);
}

// On a finished training session: "Download balls (CSV)", one row per ball.
export async function checkBallsCsv(t, page, balls) {
  const csv = await fetchLink(t, page, '#session-balls-csv');
  t.check(csv.status === 200 && csv.records[0][0] === 'index', `balls CSV: ${csv.status} ${csv.records[0]}`);
  t.check(csv.records.length === balls + 1, `balls CSV has ${csv.records.length - 1} rows, not ${balls}`);
}
