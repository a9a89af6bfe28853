// An editor for a list of coach objectives [{quantity, goal, weight}].
import { el, clear } from './util.js';
import { coachOnly } from './catalog.js';
import { isCoach } from './api.js';

let editorCount = 0;

export function objectivesEditor(quantities, { label = 'Objective', max = 16 } = {}) {
  const prefix = `obj${++editorCount}`;
  const list = el('div', { class: 'objectives' });
  const empty = el('p', { class: 'muted' }, 'No objectives: the planner aims only at the target.');
  const addBtn = coachOnly(el('button', { type: 'button', class: 'secondary' }, 'Add objective'));
  let rows = [];

  function render() {
    clear(list);
    if (!rows.length) list.append(empty);
    rows.forEach((row, i) => {
      const n = i + 1;
      const q = el('select', { id: `${prefix}-q${n}`, 'aria-label': `${label} ${n} quantity` });
      for (const name of quantities) {
        q.append(el('option', { value: name, selected: name === row.quantity }, name));
      }
      if (!quantities.includes(row.quantity)) q.append(el('option', { value: row.quantity, selected: true }, row.quantity));
      q.addEventListener('change', () => { row.quantity = q.value; });
      const g = el('select', { id: `${prefix}-g${n}`, 'aria-label': `${label} ${n} goal` },
        el('option', { value: 'max', selected: row.goal === 'max' }, 'max'),
        el('option', { value: 'min', selected: row.goal === 'min' }, 'min'));
      g.addEventListener('change', () => { row.goal = g.value; });
      const w = el('input', { id: `${prefix}-w${n}`, type: 'number', step: 'any', min: '0',
        value: String(row.weight), 'aria-label': `${label} ${n} weight`, inputmode: 'decimal' });
      w.addEventListener('input', () => { row.weight = w.value; });
      const rm = el('button', { type: 'button', class: 'icon', 'aria-label': `Remove ${label.toLowerCase()} ${n}` }, '✕');
      rm.addEventListener('click', () => { rows.splice(i, 1); render(); });
      [q, g, w, rm].forEach(coachOnly);
      list.append(el('div', { class: 'objective-row' }, el('span', { class: 'muted' }, `${n}.`), q, g, w, rm));
    });
    addBtn.disabled = !isCoach() || rows.length >= max;
  }

  addBtn.addEventListener('click', () => {
    rows.push({ quantity: quantities[0], goal: 'max', weight: 0.5 });
    render();
  });

  const element = el('div', { class: 'objectives-editor' }, list, addBtn);
  return {
    element,
    setValue(objectives) {
      rows = (objectives || []).map((o) => ({ quantity: o.quantity, goal: o.goal, weight: o.weight }));
      render();
    },
    // The objectives as the API takes them; weights that are not numbers are sent as typed so
    // that the server names the field at fault.
    getValue() {
      return rows.map((r) => {
        const w = typeof r.weight === 'number' ? r.weight : Number(String(r.weight).trim());
        return { quantity: r.quantity, goal: r.goal, weight: String(r.weight).trim() === '' || Number.isNaN(w) ? r.weight : w };
      });
    },
  };
}
