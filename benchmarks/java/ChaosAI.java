// A player that stresses GameState.issue: actions for busy units, two actions for one unit, illegal actions.
//
// Each cycle, for every own unit (idle or busy) it may give one action, sometimes a second one for the same
// unit, drawn either from the unit's legal list or at random from all action kinds (most of those illegal).
// The draws come from java.util.Random seeded with the system property beclone.chaos.seed (default 0) plus
// the instance number, so a run is repeatable. Games played with it, recorded by GameRunner --trace, show
// what the reference's issueSafe + issue do with such player actions; BeClone's engine must replay them.
import ai.core.AI;
import ai.core.ParameterSpecification;
import java.util.ArrayList;
import java.util.List;
import java.util.Random;
import rts.GameState;
import rts.PhysicalGameState;
import rts.PlayerAction;
import rts.UnitAction;
import rts.units.Unit;
import rts.units.UnitType;
import rts.units.UnitTypeTable;

public class ChaosAI extends AI {
    static int instances = 0;
    final UnitTypeTable utt;
    final Random r;

    public ChaosAI(UnitTypeTable utt) {
        this.utt = utt;
        long seed = Long.parseLong(System.getProperty("beclone.chaos.seed", "0"));
        this.r = new Random(seed * 1000 + instances++);
    }

    @Override
    public void reset() {}

    @Override
    public AI clone() {
        return new ChaosAI(utt);
    }

    @Override
    public List<ParameterSpecification> getParameters() {
        return new ArrayList<>();
    }

    UnitAction draw(Unit u, GameState gs) {
        if (r.nextDouble() < 0.6) {
            List<UnitAction> legal = u.getUnitActions(gs);
            return legal.get(r.nextInt(legal.size()));
        }
        PhysicalGameState pgs = gs.getPhysicalGameState();
        int dir = r.nextInt(4);
        switch (r.nextInt(6)) {
            case 0: return new UnitAction(UnitAction.TYPE_NONE, 1 + r.nextInt(15));
            case 1: return new UnitAction(UnitAction.TYPE_MOVE, dir);
            case 2: return new UnitAction(UnitAction.TYPE_HARVEST, dir);
            case 3: return new UnitAction(UnitAction.TYPE_RETURN, dir);
            case 4: {
                List<UnitType> types = utt.getUnitTypes();
                UnitType t = types.get(1 + r.nextInt(types.size() - 1));
                return new UnitAction(UnitAction.TYPE_PRODUCE, dir, t);
            }
            default:
                return new UnitAction(UnitAction.TYPE_ATTACK_LOCATION, r.nextInt(pgs.getWidth()), r.nextInt(pgs.getHeight()));
        }
    }

    @Override
    public PlayerAction getAction(int player, GameState gs) {
        PlayerAction pa = new PlayerAction();
        for (Unit u : gs.getPhysicalGameState().getUnits()) {
            if (u.getPlayer() != player) continue;
            boolean busy = gs.getActionAssignment(u) != null;
            if (r.nextDouble() < (busy ? 0.8 : 0.2)) continue;
            pa.addUnitAction(u, draw(u, gs));
            if (r.nextDouble() < 0.25) pa.addUnitAction(u, draw(u, gs));
        }
        return pa;
    }
}
