// Settings: each strategy's stored parameters and the coach's objectives.
import { el, clear, when } from '../util.js';
import { getTagged, putIfMatch, isStale, isCoach, problemBox, showProblem, forgetToken } from '../api.js';
import { refreshStrategies, quantities, coachOnly, select } from '../catalog.js';
import { objectivesEditor } from '../objectives.js';

export function createSettingsView(root) {
  const stratErr = problemBox();
  const stratOk = el('p', { class: 'ok', role: 'status' });
  const stratHost = el('div');
  const paramsForm = el('form', { class: 'grid-form', id: 'params-form', 'aria-label': 'Strategy parameters', novalidate: true });
  const objErr = problemBox();
  const objOk = el('p', { class: 'ok', role: 'status', id: 'objectives-status' });
  const objHost = el('div');
  const objSave = coachOnly(el('button', { type: 'button' }, 'Save objectives'));
  const objUpdated = el('p', { class: 'muted', id: 'objectives-updated' });
  const tokenBtn = el('button', { type: 'button', class: 'secondary' }, 'Forget the coach token');
  tokenBtn.hidden = !isCoach();
  tokenBtn.addEventListener('click', () => { forgetToken(); window.location.reload(); });

  root.append(
    el('div', { class: 'two-col' },
      el('section', { class: 'card', 'aria-label': 'Strategy parameters' },
        el('h2', {}, 'Strategy parameters'),
        el('p', { class: 'muted' }, 'Stored per strategy; a new match uses them unless it names its own.'),
        stratHost, paramsForm, stratOk, stratErr),
      el('section', { class: 'card', 'aria-label': 'Coach objectives' },
        el('h2', {}, 'Coach objectives'),
        el('p', { class: 'muted' }, 'Added to every strike the robot plans (matches started from now, and drills).'),
        objHost, el('div', { class: 'row' }, objSave), objUpdated, objOk, objErr,
        el('div', { class: 'row' }, tokenBtn))));

  let list = [];
  let current = null;
  let editor = null;
  // The ETags of the settings as last read: a save sends them as If-Match, so that it cannot
  // overwrite unseen what someone else saved meanwhile (412: reloaded, and the coach is told).
  let strategyEtag = null;
  let objectivesEtag = null;
  const staleProblem = {
    title: 'Changed by someone else', status: 412,
    detail: 'someone else changed these settings; reloaded — check them and save again',
  };

  async function loadStrategy(name) {
    const { data, etag } = await getTagged(`/api/strategies/${encodeURIComponent(name)}`);
    strategyEtag = etag;
    renderParams(data);
  }

  async function loadObjectives() {
    const { data, etag } = await getTagged('/api/objectives');
    objectivesEtag = etag;
    editor.setValue(data.objectives);
    objUpdated.textContent = data.updated_at ? `Last changed ${when(data.updated_at)}` : 'Never changed';
  }

  function renderParams(strategy) {
    current = strategy;
    clear(paramsForm);
    paramsForm.append(el('p', {}, strategy.description || ''));
    for (const p of strategy.parameters || []) {
      const id = `param-${p.name}`;
      const value = strategy.config && strategy.config[p.name] !== undefined ? strategy.config[p.name] : p.default;
      const input = coachOnly(el('input', {
        id, name: p.name, type: 'number', step: 'any', value: String(value), inputmode: 'decimal',
        min: p.min ?? undefined, max: p.max ?? undefined, 'aria-describedby': id + '-help',
      }));
      const unit = p.unit && p.unit !== '-' ? ` [${p.unit}]` : '';
      paramsForm.append(el('div', { class: 'field' },
        el('label', { for: id }, p.name + unit),
        input,
        el('small', { id: id + '-help', class: 'muted' },
          `${p.description || ''} (${p.min ?? '−∞'} to ${p.max ?? '∞'}, default ${p.default})`)));
    }
    paramsForm.append(el('div', { class: 'row' },
      coachOnly(el('button', { type: 'submit' }, 'Save parameters')),
      coachOnly(el('button', { type: 'button', class: 'secondary', onclick: resetDefaults }, 'Defaults'))));
  }

  function resetDefaults() {
    for (const p of current.parameters || []) {
      const input = paramsForm.querySelector(`#param-${CSS.escape(p.name)}`);
      if (input) input.value = String(p.default);
    }
  }

  paramsForm.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    showProblem(stratErr, null);
    stratOk.textContent = '';
    const params = {};
    for (const p of current.parameters || []) {
      const input = paramsForm.querySelector(`#param-${CSS.escape(p.name)}`);
      const text = input.value.trim();
      // Not a number: sent as typed, so that the server names the field and says why.
      params[p.name] = text !== '' && Number.isFinite(Number(text)) ? Number(text) : text;
    }
    try {
      const { data: s, etag } = await putIfMatch(
        `/api/strategies/${encodeURIComponent(current.name)}/config`, { params }, strategyEtag);
      strategyEtag = etag;
      const i = list.findIndex((x) => x.name === s.name);
      if (i >= 0) list[i] = s;
      renderParams(s);
      stratOk.textContent = `Saved ${s.name}'s parameters.`;
      refreshStrategies().catch(() => {});
    } catch (err) {
      if (!isStale(err)) {
        showProblem(stratErr, err);
        return;
      }
      showProblem(stratErr, { problem: staleProblem });
      try {
        await loadStrategy(current.name);
      } catch (again) {
        showProblem(stratErr, again);
      }
    }
  });

  objSave.addEventListener('click', async () => {
    showProblem(objErr, null);
    objOk.textContent = '';
    try {
      const { data: r, etag } = await putIfMatch('/api/objectives', { objectives: editor.getValue() },
        objectivesEtag);
      objectivesEtag = etag;
      editor.setValue(r.objectives);
      objUpdated.textContent = `Last changed ${when(r.updated_at)}`;
      objOk.textContent = `Saved ${r.objectives.length} objective${r.objectives.length === 1 ? '' : 's'}.`;
    } catch (err) {
      if (!isStale(err)) {
        showProblem(objErr, err);
        return;
      }
      showProblem(objErr, { problem: staleProblem });
      try {
        await loadObjectives();
      } catch (again) {
        showProblem(objErr, again);
      }
    }
  });

  async function load() {
    showProblem(stratErr, null);
    showProblem(objErr, null);
    try {
      list = await refreshStrategies();
      const [label, sel] = select('Strategy', 'settings-strategy', list.map((s) => s.name), current ? current.name : list[0]?.name);
      sel.addEventListener('change', async () => {
        showProblem(stratErr, null);
        stratOk.textContent = '';
        try {
          await loadStrategy(sel.value);
        } catch (err) {
          showProblem(stratErr, err);
        }
      });
      stratHost.replaceChildren(el('div', { class: 'field' }, label, sel));
      if (list.length) await loadStrategy(sel.value);
    } catch (err) {
      showProblem(stratErr, err);
    }
    try {
      const qs = await quantities();
      editor = objectivesEditor(qs, { label: 'Objective' });
      objHost.replaceChildren(editor.element);
      await loadObjectives();
    } catch (err) {
      showProblem(objErr, err);
    }
  }

  return { show() { stratOk.textContent = ''; objOk.textContent = ''; load(); } };
}
