// Timing server for the search benchmark: microRTS's NaiveMCTS and MonteCarlo on a given game state.
//
// Usage: java -cp <classes>:<microRTS jars> SearchBench
// One command per line on stdin, one JSON line per answer on stdout (one warm JVM for a whole run, so its
// rounds can alternate with the Python side's):
//
//   state MAP CYCLE BOT
//       loads MAP (unit-type table 2, cancel-both, unit IDs from 0) and plays BOT (a class name, built with
//       its UnitTypeTable constructor) for both players with the loop of rts.Game (getAction for both on the
//       same state, issueSafe player 0 then 1, cycle) until the first cycle >= CYCLE at which player 0 has
//       an idle unit, and keeps that state. -> {"time":t,"res":[r0,r1],"units":[[id,type,player,x,y,hp,
//       carried],...],"pending":[[id,type,parameter,x,y,unitType,time],...]}
//   search ALGO ITERATIONS CALLS
//       CALLS decisions of a fresh ALGO (NaiveMCTS or MonteCarlo, microRTS's default parameters but no time
//       budget and ITERATIONS playouts per decision) for player 0 on a clone of the kept state.
//       -> {"calls":n,"playouts":total over the calls,"ns":wall,"cpu_ns":main-thread CPU}
//   timed ALGO CALLS
//       CALLS decisions of ALGO with microRTS's defaults (100 ms, no iteration budget).
//       -> {"calls":n,"playouts":total,"ns":wall,"cpu_ns":main-thread CPU}
//   choose ALGO ITERATIONS CALLS
//       as search, but answers the decisions: -> {"calls":n,"actions":[[[id,type,parameter,x,y,unitType],...],...]}
//   games ALGO ITERATIONS OPPONENT MAP GAMES MAX_CYCLES
//       GAMES games of ALGO (as in search, ITERATIONS playouts per decision) as player 0 against OPPONENT (a
//       class name, built with its UnitTypeTable constructor) as player 1 on MAP, with the loop of rts.Game,
//       until game over or MAX_CYCLES. -> {"games":n,"results":[[winner,cycles],...]}
//   quit
// Errors are answered as {"error":"..."} and the server goes on.
import ai.RandomBiasedAI;
import ai.core.AI;
import ai.evaluation.SimpleSqrtEvaluationFunction3;
import ai.mcts.naivemcts.NaiveMCTS;
import ai.montecarlo.MonteCarlo;
import java.lang.management.ManagementFactory;
import java.lang.management.ThreadMXBean;
import java.util.Map;
import rts.GameState;
import rts.PhysicalGameState;
import rts.PlayerAction;
import rts.UnitAction;
import rts.UnitActionAssignment;
import rts.units.Unit;
import rts.units.UnitTypeTable;

public class SearchBench {
    static final ThreadMXBean THREADS = ManagementFactory.getThreadMXBean();
    static final UnitTypeTable UTT = new UnitTypeTable(2, 1);
    static GameState kept;

    static String state(String[] w) throws Exception {
        String map = w[1];
        int cycle = Integer.parseInt(w[2]);
        Class<?> c = Class.forName(w[3]);
        Unit.next_ID = 0;
        GameState gs = new GameState(PhysicalGameState.load(map, UTT), UTT);
        AI a0 = (AI) c.getConstructor(UnitTypeTable.class).newInstance(UTT);
        AI a1 = (AI) c.getConstructor(UnitTypeTable.class).newInstance(UTT);
        boolean over = false;
        while (!over && !(gs.getTime() >= cycle && gs.canExecuteAnyAction(0))) {
            PlayerAction pa0 = a0.getAction(0, gs);
            PlayerAction pa1 = a1.getAction(1, gs);
            gs.issueSafe(pa0);
            gs.issueSafe(pa1);
            over = gs.cycle();
        }
        if (over) throw new Exception("the game ended at cycle " + gs.getTime() + " before cycle " + cycle);
        kept = gs;
        StringBuilder units = new StringBuilder(), pending = new StringBuilder();
        for (Unit u : gs.getUnits()) {
            if (units.length() > 0) units.append(',');
            units.append('[').append(u.getID()).append(",\"").append(u.getType().name).append("\",")
                    .append(u.getPlayer()).append(',').append(u.getX()).append(',').append(u.getY()).append(',')
                    .append(u.getHitPoints()).append(',').append(u.getResources()).append(']');
            UnitActionAssignment uaa = gs.getActionAssignment(u);
            if (uaa != null) {
                UnitAction a = uaa.action;
                if (pending.length() > 0) pending.append(',');
                pending.append('[').append(u.getID()).append(',').append(a.getType()).append(',')
                        .append(a.getDirection()).append(',').append(a.getLocationX()).append(',')
                        .append(a.getLocationY()).append(',')
                        .append(a.getUnitType() == null ? "null" : "\"" + a.getUnitType().name + "\"").append(',')
                        .append(uaa.time).append(']');
            }
        }
        return "{\"time\":" + gs.getTime() + ",\"res\":[" + gs.getPlayer(0).getResources() + ","
                + gs.getPlayer(1).getResources() + "],\"units\":[" + units + "],\"pending\":[" + pending + "]}";
    }

    static AI build(String algo, int timeMs, int iterations) throws Exception {
        if (algo.equals("NaiveMCTS"))
            return new NaiveMCTS(timeMs, iterations, 100, 10, 0.3f, 0.0f, 0.4f, new RandomBiasedAI(),
                    new SimpleSqrtEvaluationFunction3(), true);
        if (algo.equals("MonteCarlo"))
            return new MonteCarlo(timeMs, iterations, 100, 100, new RandomBiasedAI(), new SimpleSqrtEvaluationFunction3());
        throw new Exception("unknown search " + algo + " (NaiveMCTS or MonteCarlo)");
    }

    static long runs(AI ai) {
        if (ai instanceof NaiveMCTS) return ((NaiveMCTS) ai).total_runs;
        return ((MonteCarlo) ai).total_runs;
    }

    static String decide(String algo, int timeMs, int iterations, int calls) throws Exception {
        if (kept == null) throw new Exception("no state: send a state command first");
        long playouts = 0, ns = 0, cpu = 0;
        for (int i = 0; i < calls; i++) {
            AI ai = build(algo, timeMs, iterations);
            ai.reset();
            GameState gs = kept.clone();
            long c0 = THREADS.getCurrentThreadCpuTime(), t0 = System.nanoTime();
            ai.getAction(0, gs);
            ns += System.nanoTime() - t0;
            cpu += THREADS.getCurrentThreadCpuTime() - c0;
            playouts += runs(ai);
        }
        return "{\"calls\":" + calls + ",\"playouts\":" + playouts + ",\"ns\":" + ns + ",\"cpu_ns\":" + cpu + "}";
    }

    static String choose(String algo, int iterations, int calls) throws Exception {
        if (kept == null) throw new Exception("no state: send a state command first");
        StringBuilder all = new StringBuilder();
        for (int i = 0; i < calls; i++) {
            AI ai = build(algo, -1, iterations);
            ai.reset();
            PlayerAction pa = ai.getAction(0, kept.clone());
            StringBuilder one = new StringBuilder();
            for (util.Pair<Unit, UnitAction> ua : pa.getActions()) {
                UnitAction a = ua.m_b;
                if (one.length() > 0) one.append(',');
                one.append('[').append(ua.m_a.getID()).append(',').append(a.getType()).append(',')
                        .append(a.getDirection()).append(',').append(a.getLocationX()).append(',')
                        .append(a.getLocationY()).append(',')
                        .append(a.getUnitType() == null ? "null" : "\"" + a.getUnitType().name + "\"").append(']');
            }
            if (i > 0) all.append(',');
            all.append('[').append(one).append(']');
        }
        return "{\"calls\":" + calls + ",\"actions\":[" + all + "]}";
    }

    static String games(String[] w) throws Exception {
        String algo = w[1], opponent = w[3], map = w[4];
        int iterations = Integer.parseInt(w[2]), games = Integer.parseInt(w[5]), maxCycles = Integer.parseInt(w[6]);
        Class<?> c = Class.forName(opponent);
        StringBuilder results = new StringBuilder();
        for (int g = 0; g < games; g++) {
            Unit.next_ID = 0;
            GameState gs = new GameState(PhysicalGameState.load(map, UTT), UTT);
            AI a0 = build(algo, -1, iterations);
            AI a1 = (AI) c.getConstructor(UnitTypeTable.class).newInstance(UTT);
            a0.reset();
            a1.reset();
            boolean over;
            do {
                PlayerAction pa0 = a0.getAction(0, gs);
                PlayerAction pa1 = a1.getAction(1, gs);
                gs.issueSafe(pa0);
                gs.issueSafe(pa1);
                over = gs.cycle();
            } while (!over && gs.getTime() < maxCycles);
            if (g > 0) results.append(',');
            results.append('[').append(gs.winner()).append(',').append(gs.getTime()).append(']');
        }
        return "{\"games\":" + games + ",\"results\":[" + results + "]}";
    }

    public static void main(String[] args) throws Exception {
        Harness.serve(Map.of(
                "state", SearchBench::state,
                "search", w -> decide(w[1], -1, Integer.parseInt(w[2]), Integer.parseInt(w[3])),
                "timed", w -> decide(w[1], 100, -1, Integer.parseInt(w[2])),
                "games", SearchBench::games,
                "choose", w -> choose(w[1], Integer.parseInt(w[2]), Integer.parseInt(w[3]))));
    }
}
