// Headless games on the reference Java microRTS, for side-by-side measurements and recordings.
//
// Usage: java -cp <classes>:<microRTS jars> GameRunner --map PATH --ai0 CLASS --ai1 CLASS
//            [--games N] [--warmup N] [--max-cycles N] [--utt 2] [--conflict 1] [--trace PATH]
//
// The loop is microRTS's: each cycle both AIs are asked on the same state, player 0's action is
// issued (issueSafe) before player 1's, then the game cycles, until game over or the cycle limit.
// Unit IDs restart at 0 for every game. An AI class is built with its (UnitTypeTable) constructor,
// or with no arguments. One JSON line per timed game goes to stdout, then a summary line:
//   {"game":i,"winner":w,"cycles":c,"ns":t}
//   {"summary":true,"games":n,"cycles":total,"ns":total_ns}
// --trace writes the first timed game in the golden JSON-lines format.
import ai.core.AI;
import java.io.FileWriter;
import java.io.PrintWriter;
import java.util.Map;
import rts.GameState;
import rts.PhysicalGameState;
import rts.PlayerAction;
import rts.UnitActionAssignment;
import rts.units.Unit;
import rts.units.UnitTypeTable;
import util.Pair;

public class GameRunner {
    static String quote(String s) {
        return "\"" + s.replace("\\", "\\\\").replace("\"", "\\\"") + "\"";
    }

    static String units(GameState gs) {
        StringBuilder b = new StringBuilder("[");
        boolean first = true;
        for (Unit u : gs.getPhysicalGameState().getUnits()) {
            if (!first) b.append(',');
            first = false;
            UnitActionAssignment a = gs.getActionAssignment(u);
            String act = a == null ? "-" : a.action.toString() + "@" + a.time;
            b.append('[').append(u.getID()).append(',').append(quote(u.getType().name)).append(',')
             .append(u.getPlayer()).append(',').append(u.getX()).append(',').append(u.getY()).append(',')
             .append(u.getHitPoints()).append(',').append(u.getResources()).append(',').append(quote(act)).append(']');
        }
        return b.append(']').toString();
    }

    static String state(GameState gs, String tag) {
        return "{\"t\":" + gs.getTime() + ",\"tag\":\"" + tag + "\",\"res\":[" + gs.getPlayer(0).getResources() + ","
                + gs.getPlayer(1).getResources() + "],\"units\":" + units(gs) + "}";
    }

    static String actions(int t, int player, PlayerAction pa) {
        StringBuilder b = new StringBuilder("{\"t\":" + t + ",\"issue_player\":" + player + ",\"actions\":[");
        boolean first = true;
        for (Pair<Unit, rts.UnitAction> p : pa.getActions()) {
            if (!first) b.append(',');
            first = false;
            b.append('[').append(p.m_a.getID()).append(',').append(quote(p.m_b.toString())).append(']');
        }
        return b.append("]}").toString();
    }

    public static void main(String[] args) throws Exception {
        Map<String, String> o = Harness.options(args, "--map", "--ai0", "--ai1", "--games", "--warmup", "--max-cycles",
                "--utt", "--conflict", "--trace");
        String map = o.get("--map"), ai0 = o.get("--ai0"), ai1 = o.get("--ai1"), trace = o.get("--trace");
        int games = Harness.option(o, "--games", 1), warmup = Harness.option(o, "--warmup", 0);
        int maxCycles = Harness.option(o, "--max-cycles", 3000);
        int version = Harness.option(o, "--utt", 2), conflict = Harness.option(o, "--conflict", 1);
        UnitTypeTable utt = new UnitTypeTable(version, conflict);
        long totalNs = 0, totalCycles = 0;
        for (int g = 0; g < warmup + games; g++) {
            boolean timed = g >= warmup;
            PrintWriter tw = timed && g == warmup && trace != null ? new PrintWriter(new FileWriter(trace)) : null;
            Unit.next_ID = 0;
            PhysicalGameState pgs = PhysicalGameState.load(map, utt);
            GameState gs = new GameState(pgs, utt);
            AI a0 = Harness.build(ai0, utt), a1 = Harness.build(ai1, utt);
            a0.reset();
            a1.reset();
            if (tw != null) tw.println(state(gs, "init"));
            long t0 = System.nanoTime();
            boolean over;
            do {
                PlayerAction pa0 = a0.getAction(0, gs);
                PlayerAction pa1 = a1.getAction(1, gs);
                if (tw != null) {
                    tw.println(actions(gs.getTime(), 0, pa0));
                    tw.println(actions(gs.getTime(), 1, pa1));
                }
                gs.issueSafe(pa0);
                gs.issueSafe(pa1);
                over = gs.cycle();
                if (tw != null) tw.println(state(gs, "after_cycle"));
            } while (!over && gs.getTime() < maxCycles);
            long ns = System.nanoTime() - t0;
            if (tw != null) tw.close();
            if (timed) {
                totalNs += ns;
                totalCycles += gs.getTime();
                System.out.println("{\"game\":" + (g - warmup) + ",\"winner\":" + gs.winner() + ",\"cycles\":"
                        + gs.getTime() + ",\"ns\":" + ns + "}");
            }
        }
        System.out.println("{\"summary\":true,\"games\":" + games + ",\"cycles\":" + totalCycles + ",\"ns\":" + totalNs + "}");
    }
}
