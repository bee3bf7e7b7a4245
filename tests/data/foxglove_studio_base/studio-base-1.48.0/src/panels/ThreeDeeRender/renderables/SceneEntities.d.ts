import { SettingsTreeAction } from "@foxglove/studio";
import { TopicEntities } from "./TopicEntities";
import { Renderer } from "../Renderer";
import { SceneExtension } from "../SceneExtension";
import { SettingsTreeEntry } from "../SettingsManager";
import { BaseSettings } from "../settings";
export type LayerSettingsEntity = BaseSettings & {
    color: string | undefined;
    selectedIdVariable: string | undefined;
};
export declare class FoxgloveSceneEntities extends SceneExtension<TopicEntities> {
    private primitivePool;
    constructor(renderer: Renderer);
    settingsNodes(): SettingsTreeEntry[];
    startFrame(currentTime: bigint, renderFrameId: string, fixedFrameId: string): void;
    setColorScheme(colorScheme: "dark" | "light", _backgroundColor: THREE.Color | undefined): void;
    handleSettingsAction: (action: SettingsTreeAction) => void;
    private handleSceneUpdate;
    private _getTopicEntities;
    dispose(): void;
}
