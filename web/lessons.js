// Lessons: short setups of the page, each a link (link.js) with a two-line explanation next to
// it, for a teacher to walk a class through the paper's ideas. Each link also says what to watch
// once it has set the page up; the page shows that above the world (classroom.js).

import { writeLink } from './link.js';

/** Each lesson: a title, what to do and watch, and its links: `[label, fields it sets, what to watch]`. */
const LESSONS = [
  {
    title: 'One instruction, two specs',
    text: 'The same task, F check_letter_left, with the letter\'s detectable area where the paper puts it. '
      + 'Open the second link: the area moved, and the same agent goes somewhere else to check the letter.',
    links: [
      ['area in front', { f: 'F check_letter_left', s: 'nav1', seed: '1', greedy: '1', run: '1' },
        'The agent drives to the white-outlined disc in front of the left letter and checks it there. Then open "area moved".'],
      ['area moved', { f: 'F check_letter_left', s: 'nav1', seed: '1', greedy: '1', run: '1', 'spec.check_letter_left': '3,-45,1' },
        'The same agent and task, the disc moved: the faint trail is the path it took before, the bright one where it goes now. Drag the disc yourself and watch the path follow.'],
    ],
  },
  {
    title: 'Check a letter twice',
    text: 'Scenario 2 names each letter twice, each with its own detectable area: the task asks to check the left '
      + 'letter from one place and then from another. Watch the automaton step through both.',
    links: [['two places', {
      f: 'F(check_letter_left_1 & F check_letter_left_2)', s: 'nav2', seed: '2', greedy: '1', run: '1',
      'spec.check_letter_left_1': '2,-40,1', 'spec.check_letter_left_2': '2,50,1',
    }, 'Two discs for one letter: the agent checks it from the first, then the second; the next symbol\'s disc is the one outlined in white.']],
  },
  {
    title: 'The order matters',
    text: 'F(a & F b) means a, then later b. Compare the two links: the same boxes, the other order, '
      + 'another automaton — and the agent goes to the boxes the other way round.',
    links: [
      ['red, then blue', { f: 'F(reach_redbox & F reach_bluebox)', s: 'nav1', seed: '3', greedy: '1', run: '1' },
        'The red box first, then the blue one. Then open "blue, then red": the faint trail stays to compare.'],
      ['blue, then red', { f: 'F(reach_bluebox & F reach_redbox)', s: 'nav1', seed: '3', greedy: '1', run: '1' },
        'The same boxes the other way round: the bright trail is this order, the faint one the other.'],
    ],
  },
  {
    title: 'Avoid until',
    text: '!a U b: b must come, and a must not happen before it. Step the playground through {a} to see the task '
      + 'fail at once; the trace grid shows the !a row staying true while the agent keeps away.',
    links: [['avoid the letter', { f: '!check_letter_left U reach_bluebox', s: 'nav1', seed: '4', greedy: '1', run: '1' },
      'The agent goes to the blue box and keeps out of the letter\'s disc on the way: entering it would make the task false.']],
  },
  {
    title: 'Two methods, one map',
    text: 'The same task and spec for two agents trained alike: SIAMS (yellow), which reads the spec through FiLM, '
      + 'and Naive (the cyan ring), which gets it beside the state. Drag the disc and watch both follow it. On this '
      + 'page\'s state observation both succeed; the paper\'s gap between them is on camera images.',
    links: [['SIAMS and Naive', {
      f: 'F check_letter_left', s: 'nav1', seed: '5', greedy: '1', run: '1', beside: 'shipped',
      'spec.check_letter_left': '2,30,1',
    }, 'Two agents, one task: the yellow one is SIAMS, the cyan ring the shipped Naive agent, each with its own trail. '
      + 'Drag the disc and both go to it.']],
  },
  {
    title: 'Curriculum, or none',
    text: 'Two training setups to run side by side in two tabs: the symbol-number curriculum and none. '
      + 'Watch the heatmap: with the curriculum the one-symbol rows brighten first; without, most stay dark.',
    links: [
      ['with the curriculum', { f: 'F check_letter_left', s: 'nav1', 'train.curriculum': 'symbol', 'train.obs': 'state', 'train.test-every': '10' },
        'The training panel below is set up: press Start there and watch the heatmap fill level by level.'],
      ['without', { f: 'F check_letter_left', s: 'nav1', 'train.curriculum': 'none', 'train.obs': 'state', 'train.test-every': '10' },
        'The training panel below is set up without the curriculum: press Start there and compare its heatmap.'],
    ],
  },
];

/**
 * Fills `list` (a <ul>) with the lessons and their links; `onOpen({ title, label, watch, section })`
 * runs when a link is followed, before the page reads its address (`section`: the id of the
 * card the lesson is about, `world` or `train`).
 */
export function renderLessons(list, onOpen) {
  list.replaceChildren(...LESSONS.map((lesson) => {
    const li = document.createElement('li');
    li.dataset.testid = 'lesson';
    const title = document.createElement('strong');
    title.textContent = lesson.title;
    const links = lesson.links.map(([label, fields, watch]) => {
      const a = document.createElement('a');
      a.href = writeLink(Object.entries(fields));
      a.textContent = label;
      a.dataset.testid = 'lesson-link';
      const section = Object.keys(fields).some((k) => k.startsWith('train.')) ? 'train' : 'world';
      a.addEventListener('click', () => onOpen({ title: lesson.title, label, watch, section }));
      return a;
    });
    const text = document.createElement('p');
    text.className = 'hint';
    text.textContent = lesson.text;
    li.append(title, ' — ', ...links.flatMap((a, i) => (i ? [' · ', a] : [a])), text);
    return li;
  }));
}
